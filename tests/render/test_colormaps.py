#!/usr/bin/env python3
"""test_colormaps.py: the tables in render/colormap.c are what gen_colormaps.py
generates from the colormaps' published definitions (exactly, byte for byte),
and the generated viridis follows the published 8-bit values within 1 level."""
import os
import re
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, here)
import gen_colormaps  # noqa: E402

passed = failed = 0


def check(ok, message):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print("FAIL test_colormaps.py: " + message)


source = open(os.path.join(here, "..", "..", "render", "colormap.c")).read()
for name, table in (("viridis_table", gen_colormaps.viridis()), ("diverging_table", gen_colormaps.diverging())):
    match = re.search(name + r"\[256\]\[3\] = \{(.*?)\};", source, re.S)
    check(match is not None, "%s not found in render/colormap.c" % name)
    if not match:
        continue
    committed = [tuple(int(v) for v in t) for t in re.findall(r"\{\s*(\d+),\s*(\d+),\s*(\d+)\}", match.group(1))]
    generated = [tuple(int(round(v * 255)) for v in c) for c in table]
    check(committed == generated, "%s differs from gen_colormaps.py output (first at %s)" % (
        name, next((i for i, (a, b) in enumerate(zip(committed, generated)) if a != b), len(committed))))

# published 8-bit viridis: #440154, entry 64 #3b528b, 128 #21918c, 192 #5ec962, last #fde725
published = {0: 0x440154, 64: 0x3b528b, 128: 0x21918c, 192: 0x5ec962, 255: 0xfde725}
v = gen_colormaps.viridis()
for i, rgb in published.items():
    want = ((rgb >> 16) & 255, (rgb >> 8) & 255, rgb & 255)
    got = tuple(int(round(c * 255)) for c in v[i])
    check(all(abs(a - b) <= 1 for a, b in zip(got, want)), "viridis[%d] = %s, published %s" % (i, got, want))

print("RESULT %d %d 0" % (passed, failed))
sys.exit(1 if failed else 0)
