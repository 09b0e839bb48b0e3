#!/usr/bin/env python3
"""Checks of `pneudrive report` (tests/cli/report.sh).

usage: report_check.py html DOM.html REPORT.json SHOT.png
       report_check.py pdf TEXT.txt REPORT.json

html: DOM.html is what headless Chromium built from the report (--dump-dom); its tables are
read back: the parameters of examples/paper.json in datasheet units with the file as their
source, defaults sourced from the parameter table, the five-stage table equal to run's
--report-json at the printed digits, the robust study's rows. SHOT.png, the browser's
screenshot of the page, must show the figures: pixels of the curves' blue (31, 119, 180).
pdf: the same facts in the text pdftotext extracts (-layout).
Prints each failure; exit 1 if any.
"""
import json
import struct
import sys
import zlib
from html.parser import HTMLParser

STAGE_KEYS = [("t_start_s", 1, 4), ("t_end_s", 1, 4), ("v_mean_m_s", 1, 4), ("v_max_m_s", 1, 4),
              ("v_min_m_s", 1, 4), ("p1_end_Pa", 1e-5, 3), ("p2_end_Pa", 1e-5, 3),
              ("x_end_m", 1e3, 2)]
# (key, value, unit) as examples/paper.json gives them
FILE_PARAMS = [("cylinder.bore", "40", "mm"), ("cylinder.stroke", "400", "mm"),
               ("gas.p_supply", "6", "bar (abs.)"), ("carriage.mass", "6", "kg"),
               ("carriage.F_ext", "20", "N")]
TABLE_SOURCES = {"article", "listing", "corrected", "identified", "assumed"}


class Tables(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tables, self.current, self.row, self.cell = {}, None, None, None
        self.count = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self.count += 1
            self.current = a.get("id") or a.get("class", "") + str(self.count)
            self.tables[self.current] = []
        elif tag == "tr" and self.current:
            self.row = []
        elif tag in ("td", "th") and self.row is not None:
            self.cell = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.cell is not None:
            self.row.append(self.cell.strip())
            self.cell = None
        elif tag == "tr" and self.row is not None:
            self.tables[self.current].append(self.row)
            self.row = None
        elif tag == "table":
            self.current = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell += data


def expected_stages(report):
    rows = {}
    for st in report["stages"]:
        if st.get("present"):
            rows[st["name"]] = ["%.*f" % (d, st[k] * s) for k, s, d in STAGE_KEYS]
    return rows


def png_pixels(path):
    d = open(path, "rb").read()
    assert d[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    p, idat = 8, b""
    while p < len(d):
        n, = struct.unpack(">I", d[p:p + 4])
        t, c = d[p + 4:p + 8], d[p + 8:p + 8 + n]
        p += 12 + n
        if t == b"IHDR":
            w, h, bd, ct = struct.unpack(">IIBB", c[:10])
        elif t == b"IDAT":
            idat += c
    bpp = {2: 3, 6: 4}[ct]
    raw, stride, prev, i, rows = zlib.decompress(idat), w * bpp, bytearray(w * bpp), 0, []
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def check_html(dom, report, shot, bad):
    t = Tables()
    t.feed(open(dom, encoding="utf-8").read())
    # the parameters the file gives: key value unit as-written symbol source description
    params = {r[0]: r for r in t.tables.get("param-table", []) if len(r) == 7}
    for key, value, unit in FILE_PARAMS:
        r = params.get(key)
        if not r or r[1] != value or r[2] != unit or r[5] != "paper.json":
            bad.append("parameter %s: %s, expected %s %s from paper.json" % (key, r, value, unit))
    # the others: key value unit symbol source description, sourced from the table
    others = [r for r in t.tables.get("param-defaults", []) if len(r) == 6 and r[0] != "key"]
    defaults = sum(1 for r in others if r[4] in TABLE_SOURCES)
    if defaults < 20 or defaults != len(others):
        bad.append("%d of the %d other parameters sourced from the table" % (defaults, len(others)))
    stages = {r[0]: r[1:] for r in t.tables.get("stage-table", [])[1:]}
    for name, want in expected_stages(report).items():
        if stages.get(name) != want:
            bad.append("stage %s: %s, expected %s (report.json)" % (name, stages.get(name), want))
    study = {r[0]: r[1] for k, v in t.tables.items() if k.startswith("study") for r in v}
    if study.get("samples") != "16" or study.get("sensitivity.ranking[0].key") != "carriage.mass":
        bad.append("the robust study's rows: samples %s, ranking %s" %
                   (study.get("samples"), study.get("sensitivity.ranking[0].key")))
    w, h, bpp, rows = png_pixels(shot)
    blue = 0
    for r in rows:
        for x in range(0, w * bpp, bpp):
            if abs(r[x] - 31) < 12 and abs(r[x + 1] - 119) < 12 and abs(r[x + 2] - 180) < 12:
                blue += 1
    if blue < 500:
        bad.append("the screenshot (%dx%d) has %d pixels of the curves' blue" % (w, h, blue))
    return ("%d parameters given, %d defaults, %d stages, %d study rows, %d blue pixels in the "
            "%dx%d screenshot" % (len(params), len(others), len(stages), len(study), blue, w, h))


def check_pdf(text, report, bad):
    lines = open(text, encoding="utf-8").read().splitlines()
    for key, value, unit in FILE_PARAMS:
        hit = [l for l in lines if l.split()[:1] == [key]]
        if not hit or hit[0].split()[1] != value or unit not in hit[0] or "paper.json" not in hit[0]:
            bad.append("parameter %s: %s" % (key, hit[:1]))
    n = 0
    for name, want in expected_stages(report).items():
        hit = [l.split() for l in lines if l.split()[:1] == [name]]
        got = [h[1:] for h in hit if len(h) == 9]
        if got[:1] != [want]:
            bad.append("stage %s: %s, expected %s (report.json)" % (name, got[:1], want))
        n += 1
    if not any(l.split()[:2] == ["samples", "16"] for l in lines):
        bad.append("no study row 'samples 16'")
    return "the parameters, %d stages and the study found" % n


def main():
    mode, path, rep = sys.argv[1], sys.argv[2], json.load(open(sys.argv[3]))
    bad = []
    summary = check_html(path, rep, sys.argv[4], bad) if mode == "html" else check_pdf(path, rep, bad)
    for b in bad:
        print("FAIL " + b)
    print(summary)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
