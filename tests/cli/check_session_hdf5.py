#!/usr/bin/env python3
"""Reads a `ringalign export --hdf5` file with h5py (a reader RingAlign does not
write) and checks it holds what the session file says, read with Python's own
json module. Exit 0 if every check passes; else the first mismatch on stderr."""
import json
import math
import sys

import h5py
import numpy


def fail(message):
    print("check_session_hdf5: " + message, file=sys.stderr)
    sys.exit(1)


def same(a, b):
    return (a is None and math.isnan(b)) or (a is not None and (a == b or (math.isnan(a) and math.isnan(b))))


def main(h5_path, session_path):
    with open(session_path) as f:
        session = json.load(f)
    with h5py.File(h5_path, "r") as h5:
        attrs = h5.attrs
        for key in ("sample_id", "operator", "notes", "software_version", "created_utc", "station",
                    "board_firmware", "laser_idn", "method", "drop_unit", "thru_unit"):
            if key not in attrs:
                fail("root attribute %s missing" % key)
            value = attrs[key]
            if isinstance(value, bytes):
                value = value.decode("utf-8")
            if value != session[key]:
                fail("attribute %s is %r, the session says %r" % (key, value, session[key]))
        if not same(session["target_nm"], float(attrs["target_nm"])):
            fail("target_nm %r vs %r" % (attrs["target_nm"], session["target_nm"]))
        if int(attrs["complete"]) != int(session["complete"]):
            fail("complete %r vs %r" % (attrs["complete"], session["complete"]))
        for key in ("profile", "calibration", "result", "parameters", "chip"):
            if json.loads(attrs[key]) != session[key]:
                fail("attribute %s does not hold the session's %s" % (key, key))

        reads = h5["reads"]
        if len(reads) != len(session["reads"]):
            fail("%d reads in /reads, %d in the session" % (len(reads), len(session["reads"])))
        if reads.attrs["drop_unit"] != session["drop_unit"]:
            fail("/reads drop_unit")
        stages = session["read_stages"]
        for i, (row, want) in enumerate(zip(reads[:], session["reads"])):
            stage = row["stage"].decode("utf-8")
            if stage != stages[want[0]]:
                fail("read %d: stage %r, the session says %r" % (i, stage, stages[want[0]]))
            for column, index in (("time_s", 1), ("drop", 2), ("thru", 3)):
                if not same(want[index], float(row[column])):
                    fail("read %d: %s %r vs %r" % (i, column, row[column], want[index]))
            codes = [float(c) for c in numpy.atleast_1d(row["codes"])]
            if codes != [float(c) for c in want[4:]]:
                fail("read %d: codes %r vs %r" % (i, codes, want[4:]))

        for group in ("spectrum_before", "spectrum_after"):
            for column in ("wavelength_nm", "drop_db", "thru_db"):
                data = h5[group][column][:]
                want = session[group][column] if session[group] else []
                if len(data) != len(want) or not all(same(w, float(d)) for w, d in zip(want, data)):
                    fail("/%s/%s differs from the session's" % (group, column))
            if h5[group]["wavelength_nm"].attrs["unit"] != "nm":
                fail("/%s/wavelength_nm unit" % group)
        print("%s: %d reads, %d + %d spectrum points, sample %r: as in %s" % (
            h5_path, len(reads), len(h5["spectrum_before/wavelength_nm"]), len(h5["spectrum_after/wavelength_nm"]),
            attrs["sample_id"], session_path))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        fail("usage: check_session_hdf5.py FILE.h5 SESSION.json")
    main(sys.argv[1], sys.argv[2])
