#!/bin/sh
# Type-checks the Due sketch (ringalign_due.ino and the shared protocol core
# it includes) against the declarations-only Arduino shim in arduino-shim/.
# Nothing is linked or flashed; an error means the sketch would not build.
#
#   check-compile.sh [--host | --cross]   (default: cross if available, else host)
#
# cross: arm-none-eabi-g++ for the Due's Cortex-M3 with the Arduino SAM core's
#        own C++ flags (platform.txt: -std=gnu++11 -fno-rtti -fno-exceptions
#        -fno-threadsafe-statics), then again at -std=gnu++17.
# host:  the host g++ (or $CXX) with the same shim, when there is no cross
#        compiler; catches everything but target-size issues (int is 32 bits
#        on both, size_t and pointers are not).
set -eu

here=$(cd "$(dirname "$0")" && pwd)
sketch="$here/ringalign_due/ringalign_due.ino"
shim="$here/arduino-shim"
mode=${1:-auto}
cross=arm-none-eabi-g++

case "$mode" in
    auto) if command -v "$cross" >/dev/null 2>&1; then mode=--cross; else mode=--host; fi ;;
    --host | --cross) ;;
    *) echo "usage: $0 [--host | --cross]" >&2; exit 2 ;;
esac

# The Arduino builder compiles a .ino as C++ with <Arduino.h> included first.
common="-x c++ -include Arduino.h -I$shim -Wall -Wextra -Werror -fno-rtti -fno-exceptions -fno-threadsafe-statics -Os"
out=$(mktemp)
trap 'rm -f "$out"' EXIT

check() {  # compiler, flags...: compile the sketch to an object nobody keeps
    compiler=$1
    shift
    echo "check-compile: $compiler $*"
    # shellcheck disable=SC2086
    "$compiler" $common "$@" -c "$sketch" -o "$out"
}

if [ "$mode" = --cross ]; then
    command -v "$cross" >/dev/null 2>&1 || { echo "check-compile: $cross not found" >&2; exit 1; }
    target="-mcpu=cortex-m3 -mthumb -D__SAM3X8E__ -DF_CPU=84000000L -DARDUINO=10819 -DARDUINO_SAM_DUE -DARDUINO_ARCH_SAM"
    # Debian's gcc-arm-none-eabi has no C library (newlib is a separate
    # package): fall back on the shim's freestanding <string.h>.
    if ! echo '#include <string.h>' | "$cross" -x c++ -fsyntax-only - 2>/dev/null; then
        target="$target -ffreestanding -I$shim/freestanding"
    fi
    # shellcheck disable=SC2086
    check "$cross" $target -std=gnu++11
    # shellcheck disable=SC2086
    check "$cross" $target -std=gnu++17
else
    check "${CXX:-g++}" -std=gnu++11
    check "${CXX:-g++}" -std=gnu++17
fi
echo "check-compile: ok ($mode)"
