#!/usr/bin/python3
"""Lists an FMU's scalar variables with Python's own zip and XML readers, one per line:
name, value reference, causality, variability, type, start (%.17g, empty if none), tab-separated.
The independent reading that tests/fmu/test_fmu.cpp compares rigdrive's model description with."""
import sys
import xml.etree.ElementTree as ET
import zipfile

with zipfile.ZipFile(sys.argv[1]) as z:
    root = ET.fromstring(z.read("modelDescription.xml"))
for v in root.find("ModelVariables").findall("ScalarVariable"):
    typed = [c for c in v if c.tag in ("Real", "Integer", "Boolean", "String", "Enumeration")][0]
    start = typed.get("start", "")
    if start:
        start = "%.17g" % float({"true": 1, "false": 0}.get(start, start))
    print("\t".join([v.get("name"), v.get("valueReference"), v.get("causality", "local"),
                     v.get("variability", "continuous"), typed.tag, start]))
