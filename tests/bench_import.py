#!/usr/bin/python3
"""tests/bench_import.py - the Python peer of xsens2h5 in the import
benchmark (tests/bench_xsens2h5.sh).

  bench_import.py read SRC.mvnx OUTDIR [ELEMENT,...]
      The peer of xsens2h5 for the benchmark: a streaming reader written
      with the Python standard library (xml.etree.ElementTree.iterparse)
      and numpy, as a user would write one.  It converts every numeric
      per-frame element of the motion frames (the ones xsens2h5 imports),
      checks each value count against the entity count, stacks each
      element into an N x entities x components float64 array and saves
      it as OUTDIR/<element>.npy.  With a list of elements, only those are
      converted (the others are parsed and skipped).

Only the standard library and numpy (Debian python3-numpy).
"""
import os
import sys

NS = "{http://www.xsens.com/mvn/mvnx}"

# element -> (entity list, components): the per-frame elements of xsens.md 1.5
ELEMENTS = {
    "orientation": ("segments", 4), "position": ("segments", 3),
    "velocity": ("segments", 3), "acceleration": ("segments", 3),
    "angularVelocity": ("segments", 3), "angularAcceleration": ("segments", 3),
    "footContacts": ("footContacts", 1),
    "sensorFreeAcceleration": ("sensors", 3), "sensorAcceleration": ("sensors", 3),
    "sensorAngularVelocity": ("sensors", 3), "sensorMagneticField": ("sensors", 3),
    "sensorOrientation": ("sensors", 4),
    "jointAngle": ("joints", 3), "jointAngleXZY": ("joints", 3),
    "jointAngleErgo": ("ergoJoints", 3), "jointAngleErgoXZY": ("ergoJoints", 3),
    "centerOfMass": ("one", 3),
}


def read(src, outdir, only=None):
    import xml.etree.ElementTree as ET
    import numpy as np
    counts = {"one": 1}
    data = {}
    path = []
    for ev, el in ET.iterparse(src, events=("start", "end")):
        tag = el.tag[len(NS):] if el.tag.startswith(NS) else el.tag
        if ev == "start":
            path.append(tag)
            continue
        path.pop()
        parent = path[-1] if path else ""
        if parent == "segments" and tag == "segment":
            counts["segments"] = counts.get("segments", 0) + 1
        elif parent == "sensors" and tag == "sensor":
            counts["sensors"] = counts.get("sensors", 0) + 1
        elif parent == "joints" and tag == "joint":
            counts["joints"] = counts.get("joints", 0) + 1
        elif parent == "ergonomicJointAngles":
            counts["ergoJoints"] = counts.get("ergoJoints", 0) + 1
        elif parent == "footContactDefinition":
            counts["footContacts"] = counts.get("footContacts", 0) + 1
        elif tag == "frame":
            if el.get("type") == "normal":
                for child in el:
                    name = child.tag[len(NS):]
                    if name not in ELEMENTS or (only and name not in only):
                        continue
                    ent, comp = ELEMENTS[name]
                    v = np.array((child.text or "").split(), dtype=np.float64)
                    if v.size != counts.get(ent, 0) * comp:
                        sys.exit("%s: frame %s: <%s> has %d values, expected %d"
                                 % (src, el.get("index"), name, v.size,
                                    counts.get(ent, 0) * comp))
                    data.setdefault(name, []).append(v.reshape(-1, comp))
            el.clear()        # streaming: drop the frame once converted
    os.makedirs(outdir, exist_ok=True)
    n = 0
    for name, rows in data.items():
        a = np.stack(rows)
        n = a.shape[0]
        np.save(os.path.join(outdir, name + ".npy"), a)
    print("%s: %d frames, %d elements" % (src, n, len(data)))


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "read":
        read(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 5 and sys.argv[1] == "read":
        read(sys.argv[2], sys.argv[3], sys.argv[4].split(","))
    else:
        sys.exit(__doc__)
