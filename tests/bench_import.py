#!/usr/bin/python3
"""tests/bench_import.py - helpers of the import benchmark (tests/bench_xsens2h5.sh).

  bench_import.py repeat SRC.mvnx OUT.mvnx FRAMES
  bench_import.py repeat SRC.mvnx OUT.mvnx SIZEM
      Write an MVNX made of SRC's real motion frames repeated (in order, the
      whole sequence again and again) until FRAMES motion frames, or until
      the file holds at least SIZE megabytes (10^6 bytes; "200M"): SRC's
      header and calibration frames, then the frames with new consecutive
      index, time and ms attributes, then SRC's closing tags.  The element
      text of every frame is SRC's, byte for byte.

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
import re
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


def repeat(src, out, count):
    text = open(src, "rb").read()
    starts = [m.start() for m in re.finditer(rb'<frame [^>]*type="normal"', text)]
    if not starts:
        sys.exit("%s: no motion frames" % src)
    end = text.index(b"</frames>", starts[-1])
    # the frames' bodies (after the start tag, up to and including </frame>)
    bodies = []
    for i, s in enumerate(starts):
        e = starts[i + 1] if i + 1 < len(starts) else end
        tag_end = text.index(b">", s) + 1
        body = text[tag_end:e]
        bodies.append(body)
    head = text[:starts[0]]
    tail = text[end:]
    target = float(count[:-1]) * 1e6 if count.endswith("M") else None
    frames = None if target else int(count)
    rate = float(re.search(rb'frameRate="([0-9.]+)"', text).group(1))
    ms0 = 1542082631842
    with open(out + ".tmp", "wb") as f:
        f.write(head)
        nb = len(bodies)
        i = 0
        while (i < frames) if frames is not None else \
                (f.tell() + len(tail) < target):
            t = int(i * 1000 / rate + 0.5)  # ms since the first frame
            f.write(b'<frame time="%d" index="%d" tc="00:00:00:00" ms="%d" '
                    b'type="normal">' % (t, i, ms0 + t))
            f.write(bodies[i % nb])
            i += 1
        f.write(tail)
    os.rename(out + ".tmp", out)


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
    if len(sys.argv) == 5 and sys.argv[1] == "repeat":
        repeat(sys.argv[2], sys.argv[3], sys.argv[4])
    elif len(sys.argv) == 4 and sys.argv[1] == "read":
        read(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 5 and sys.argv[1] == "read":
        read(sys.argv[2], sys.argv[3], sys.argv[4].split(","))
    else:
        sys.exit(__doc__)
