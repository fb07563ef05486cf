#!/usr/bin/env bash
# Builds the Debian package from a configured build tree and checks what it
# ships: the binary, the man page, the desktop entry (valid, naming the session
# MIME types), the MIME type XML (valid), the AppStream metadata (valid).
#   check-deb.sh BUILD_DIR
set -euo pipefail
build=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$build" && cpack -G DEB -B "$work/out" >/dev/null)
deb=$(ls "$work"/out/ringalign_*.deb)
listing=$(dpkg -c "$deb")
fail=0
for path in ./usr/bin/ringalign ./usr/share/man/man1/ringalign.1.gz \
            ./usr/share/applications/io.github.ringalign.RingAlign.desktop \
            ./usr/share/mime/packages/io.github.ringalign.RingAlign.xml \
            ./usr/share/metainfo/io.github.ringalign.RingAlign.metainfo.xml \
            ./usr/share/icons/hicolor/scalable/apps/io.github.ringalign.RingAlign.svg; do
  grep -q " $path\$" <<<"$listing" || { echo "missing from the package: $path"; fail=1; }
done
# the libraries the binary links, HDF5 among them, are the package's dependencies
depends=$(dpkg-deb -f "$deb" Depends)
for library in libqwt-qt5 libhdf5 libnlopt libserialport; do
  grep -q "$library" <<<"$depends" || { echo "Depends does not name $library: $depends"; fail=1; }
done
dpkg-deb -x "$deb" "$work/root"
share=$work/root/usr/share
desktop-file-validate "$share/applications/io.github.ringalign.RingAlign.desktop" || fail=1
grep -q '^MimeType=.*application/x-ringalign-session;' "$share/applications/io.github.ringalign.RingAlign.desktop" ||
  { echo "the desktop entry does not name the session MIME type"; fail=1; }
xmllint --noout "$share/mime/packages/io.github.ringalign.RingAlign.xml" || fail=1
# update-mime-database reads the XML as a file manager's database would and refuses what it cannot use
mkdir -p "$work/mime/packages" && cp "$share/mime/packages/io.github.ringalign.RingAlign.xml" "$work/mime/packages/"
update-mime-database "$work/mime" || fail=1
[[ -f $work/mime/application/x-ringalign-session.xml ]] || { echo "no session type in the built database"; fail=1; }
# GIO (what GNOME's file manager asks) knows a session by its content, even named *.json
printf '{\n  "format": "ringalign-session",\n  "schema_version": 1\n}\n' >"$work/measured.json"
type=$(XDG_DATA_DIRS=$work:/usr/share gio info -a standard::content-type "$work/measured.json" |
       sed -n 's/.*standard::content-type: //p')
[[ $type == application/x-ringalign-session ]] || { echo "GIO calls a session file '$type'"; fail=1; }
appstreamcli validate --no-net "$share/metainfo/io.github.ringalign.RingAlign.metainfo.xml" || fail=1
zcat "$share/man/man1/ringalign.1.gz" | grep -q '^\.TH RINGALIGN 1' || { echo "the man page has no .TH line"; fail=1; }
((fail == 0)) && echo "package ok: $(basename "$deb"), $(wc -l <<<"$listing") entries"
exit $fail
