#!/usr/bin/env python3
"""The layout rules of a figure, read from the boxes of its text (PNEUDRIVE_PLOT_LABELS).

usage: plot_layout.py LABELS.tsv NAME

Each line of LABELS.tsv is KIND FRAME X0 Y0 X1 Y1 TEXT (page fractions, y up; KIND frame, in,
out or legend). The rules:
  1. every label and legend lies on the page;
  2. a label inside a frame lies inside it (it does not cross the axes);
  3. a label outside the frames (a title, an axis title, a panel tag) and a legend placed
     beside a frame cross no frame; a legend inside a frame lies inside it;
  4. no two labels or legends overlap (boxes that only share an edge do not).
Tolerance: 1e-4 of the page (a sixth of a pixel on a 1600 px page). Prints one line per
violation naming both labels; exit 1 if any, else 0 with a count.
"""
import sys

EPS = 1e-4


def read(path):
    frames, labels = [], []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f):
            if line.startswith("#"):
                continue
            kind, frame, x0, y0, x1, y1, *text = line.rstrip("\n").split("\t")
            box = dict(kind=kind, frame=int(frame), x0=float(x0), y0=float(y0),
                       x1=float(x1), y1=float(y1), text="\t".join(text), index=n - 1)
            (frames if kind == "frame" else labels).append(box)
    return frames, labels


def overlap(a, b):
    return (a["x0"] < b["x1"] - EPS and b["x0"] < a["x1"] - EPS and
            a["y0"] < b["y1"] - EPS and b["y0"] < a["y1"] - EPS)


def inside(a, f):
    return (a["x0"] >= f["x0"] - EPS and a["x1"] <= f["x1"] + EPS and
            a["y0"] >= f["y0"] - EPS and a["y1"] <= f["y1"] + EPS)


def name(b):
    return "%s '%s' [%.4f %.4f %.4f %.4f]" % (b["kind"], b["text"], b["x0"], b["y0"], b["x1"],
                                             b["y1"])


def main():
    path, fig = sys.argv[1], sys.argv[2]
    frames, labels = read(path)
    by_index = {f["index"]: f for f in frames}
    bad = []
    page = dict(x0=0.0, y0=0.0, x1=1.0, y1=1.0)
    for b in labels:
        if not inside(b, page):
            bad.append("off the page: " + name(b))
        own = by_index.get(b["frame"])
        if b["kind"] in ("in", "legend") and own is not None:
            if not inside(b, own):
                bad.append("crosses its frame: " + name(b))
        else:
            for f in frames:
                if overlap(b, f):
                    bad.append("crosses a frame: " + name(b))
                    break
    for i, a in enumerate(labels):
        for b in labels[i + 1:]:
            if overlap(a, b):
                bad.append("overlap: %s and %s" % (name(a), name(b)))
    for line in bad:
        print("%s: %s" % (fig, line))
    if not bad:
        print("%s: %d labels and legends in %d frames, none overlapping" %
              (fig, len(labels), len(frames)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
