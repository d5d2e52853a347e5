#!/usr/bin/env python3
"""Cross-product fuzz of the phasebench CLI (issue 18): every numeric option of the commands below
with hostile values (nan, inf, -1, 0, 1e9, 1e308, text, empty) and every file option with hostile
files (not JSON, empty, a PNG where JSON belongs, a truncated PNG, a 20000x20000 header, a missing
path). A case fails when the command crashes (a signal), times out, exits other than 0/1/2, or
prints a raw library error (json.exception, terminate, what():, filesystem error, binary bytes).

  scripts/fuzz-cli.py [--binary build/release/apps/phasebench]

Exit 1 if any case fails. The table-driven test (tests/apps/hostile_input_test.cpp) checks exit codes
and message words; this one sweeps much wider and only checks that nothing breaks."""
import argparse, os, struct, subprocess, sys, tempfile, zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAD_NUMBERS = ["nan", "inf", "-inf", "-1", "0", "1e9", "-1e9", "1e308", "abc", ""]
RAW_ERRORS = ["json.exception", "terminate called", "what():", "filesystem error", "basic_string", "stoi", "Assertion", "\ufffd"]


def png(path, w, h, rgb=(128, 96, 64), header_only=False):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    rows = b"".join(b"\x00" + bytes(rgb) * w for _ in range(h))
    idat = b"\x78\x9c" if header_only else zlib.compress(rows)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b""))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "release", "apps", "phasebench"))
    B = ap.parse_args().binary
    D = tempfile.mkdtemp(prefix="pb_fuzz_")
    png(f"{D}/rgb.png", 48, 32)
    data = open(f"{D}/rgb.png", "rb").read()
    open(f"{D}/truncated.png", "wb").write(data[: len(data) // 2])
    png(f"{D}/huge_header.png", 20000, 20000, header_only=True)
    open(f"{D}/notjson.json", "w").write("this is { not json")
    open(f"{D}/empty.json", "w").write("")
    open(f"{D}/spec.json", "w").write('{"kind": "uniform", "sources": ["%s/rgb.png"], "psi": [2]}' % D)
    # A model folder whose description files are damaged (LISTA, dictionary, FCN, render scene).
    os.makedirs(f"{D}/damaged_model")
    for f in ("network.json", "dictionary.json", "model.json", "meta.json", "spec.json"):
        open(f"{D}/damaged_model/{f}", "w").write('{"patch": 8,')
    for f in ("dictionary.npy", "w.npy", "depth.exr"):
        open(f"{D}/damaged_model/{f}", "wb").write(b"\x93NUMPY")
    r = subprocess.run([B, "--log-level", "error", "simulate", "--rgb", f"{D}/rgb.png", "--psi", "2", "--out", f"{D}/sim"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("fuzz-cli: the fixture's simulate failed: " + r.stderr)
    raw, aif, depth, o = f"{D}/sim/raw.png", f"{D}/sim/aif.exr", f"{D}/sim/depth.exr", f"{D}/out"
    cases = []
    for v in BAD_NUMBERS:
        cases += [
            ["--threads", v, "psi-to-depth", "--psi", "1"], ["--seed", v, "psi-to-depth", "--psi", "1"],
            ["regress", "--baseline", f"{D}/spec.json", "--current", f"{D}/spec.json", "--alpha", v],
            ["mask-search", "--rings", v, "--max-candidates", "1"], ["mask-search", "--radius-step", v, "--max-candidates", "1"],
            ["mask-search", "--phase-step", v, "--max-candidates", "1"], ["mask-search", "--phase-max", v, "--max-candidates", "1"],
            ["mask-search", "--r-max", v, "--max-candidates", "1"],
            ["psfde", "--r-max", v], ["psfde", "--psi-range", v], ["psf", "--psi", v, "--out", f"{o}/psf.exr"],
            ["psf", "--psi", "2", "--size", v, "--out", f"{o}/psf.exr"],
            ["mtf", "--psi", v], ["mtf", "--psi", "2", "--freq", v], ["mtf", "--psi", "2", "--freq-fc", v],
            ["mtf", "--psi-range", v, "--freq", "10"], ["mtf", "--psi", "2", "--points", v],
            ["depth-to-psi", "--depth-m", v], ["psi-to-depth", "--psi", v],
            ["simulate", "--rgb", f"{D}/rgb.png", "--psi", v, "--out", f"{o}/s"],
            ["simulate", "--rgb", f"{D}/rgb.png", "--depth", depth, "--background-m", v, "--out", f"{o}/s"],
            ["simulate", "--rgb", f"{D}/rgb.png", "--psi", "2", "--model", "linear", "--psf-basis-tolerance", v, "--out", f"{o}/s"],
            ["simulate", "--rgb", f"{D}/rgb.png", "--depth", depth, "--occlusion-group", v, "--out", f"{o}/s"],
            ["restore", "--method", "omp", "--raw", raw, "--out", f"{o}/r.png", "--stride", v],
            ["restore", "--method", "omp", "--raw", raw, "--out", f"{o}/r.png", "--max-atoms", v],
            ["restore", "--method", "omp", "--raw", raw, "--out", f"{o}/r.png", "--psis", v],
            ["restore", "--method", "omp", "--raw", raw, "--out", f"{o}/r.png", "--noise-dn", v],
            ["restore", "--method", "wiener-psi", "--raw", raw, "--out", f"{o}/r.png", "--psi", v],
            ["restore", "--method", "omp-psi", "--raw", raw, "--out", f"{o}/r.png", "--psi", v],
            ["depth", "--method", "sparse-depth", "--raw", raw, "--out", f"{o}/p.exr", "--smooth-px", v],
            ["depth", "--method", "sparse-depth", "--raw", raw, "--out", f"{o}/p.exr", "--min-texture", v],
            ["depth", "--method", "constant-psi", "--raw", raw, "--out", f"{o}/p.exr", "--psi", v],
            ["refocus", "--rgb", aif, "--depth", depth, "--out", f"{o}/f.exr", "--focus-m", v],
            ["refocus", "--rgb", aif, "--depth", depth, "--out", f"{o}/f.exr", "--f-number", v],
            ["refocus", "--rgb", aif, "--depth", depth, "--out", f"{o}/f.exr", "--layers", v],
            ["pointcloud", "--rgb", aif, "--depth", depth, "--out", f"{o}/c.ply", "--stride", v],
            ["metrics", "--ref", aif, "--test", aif, "--data-range", v],
            ["render", "--count", v, "--out", f"{o}/rend"], ["render", "--count", "1", "--timeout-s", v, "--out", f"{o}/rend"],
            ["render", "--count", "1", "--samples", v, "--out", f"{o}/rend"],
            ["render", "--count", "1", "--adaptive-threshold", v, "--out", f"{o}/rend"],
            ["render-denoise", "--scene", D, "--out", f"{o}/rd", "--sigma-space", v],
            ["fcn", "evaluate", "--images", f"{D}/no_such_set", "--out", f"{o}/fe", "--shifts", v],
            ["fcn", "evaluate", "--images", f"{D}/no_such_set", "--out", f"{o}/fe", "--prior", v],
            ["depth", "--method", "fcn", "--raw", raw, "--out", f"{o}/p.exr", "--prior", v],
        ]
        if v != "0":  # --limit 0 is valid (every item): the whole reproduction, minutes on a clean clone
            cases.append(["reproduce", "sparse", "--limit", v, "--out", f"{o}/rs"])
    for name in ["notjson.json", "empty.json", "spec.json", "rgb.png", "truncated.png", "huge_header.png", "no_such_file", "damaged_model"]:
        p = f"{D}/{name}"
        cases += [
            ["restore", "--method", "external", "--descriptor", p, "--raw", raw, "--out", f"{o}/r.png"],
            ["restore", "--method", "lista", "--model", p, "--raw", raw, "--out", f"{o}/r.png"],
            ["restore", "--method", "omp", "--dictionary", p, "--raw", raw, "--out", f"{o}/r.png"],
            ["depth", "--method", "fcn", "--model", p, "--raw", raw, "--out", f"{o}/p.exr"],
            ["restore", "--method", "demosaic", "--raw", p, "--out", f"{o}/r.png"],
            ["restore", "--method", "wiener-psi-map", "--raw", raw, "--psi-map", p, "--out", f"{o}/r.png"],
            ["train", "lista", "--spec", p, "--out", f"{o}/tl"], ["train", "fcn", "--spec", p, "--out", f"{o}/tf"],
            ["fcn", "evaluate", "--images", p, "--out", f"{o}/fe"], ["bench", "--suite", p, "--out", f"{o}/b"],
            ["fcn", "prior", "--model", p, "--images", p],
            ["dataset", "build", "--spec", p, "--out", f"{o}/ds"], ["dataset", "verify", p], ["camera", "--camera", p],
            ["psfde", "--reference", p], ["regress", "--baseline", p, "--current", p],
            ["simulate", "--rgb", p, "--psi", "1", "--out", f"{o}/s"], ["simulate", "--rgb", f"{D}/rgb.png", "--psi-map", p, "--out", f"{o}/s"],
            ["simulate", "--rgb", f"{D}/rgb.png", "--depth", p, "--out", f"{o}/s"],
            ["metrics", "--ref", p, "--test", aif], ["metrics", "--ref", aif, "--test", aif, "--mask", p],
            ["refocus", "--rgb", p, "--depth", depth, "--out", f"{o}/f.exr"], ["refocus", "--rgb", aif, "--depth", p, "--out", f"{o}/f.exr"],
            ["pointcloud", "--rgb", aif, "--depth", p, "--out", f"{o}/c.ply"],
            ["--config", p, "camera"], ["render-check", "--a", p, "--b", p],
            ["render-denoise", "--scene", p, "--out", f"{o}/rd"],
        ]
    seen, failed, exit1 = set(), [], []
    for i, a in enumerate(cases):
        if tuple(a) in seen:
            continue
        seen.add(tuple(a))
        try:
            r = subprocess.run([B, "--log-level", "error"] + a, capture_output=True, text=True, errors="replace", timeout=60)
            rc, out = r.returncode, r.stdout + r.stderr
        except subprocess.TimeoutExpired:
            rc, out = "timeout", ""
        raw_error = [w for w in RAW_ERRORS if w in out]
        if rc == 1:
            exit1.append(f"  phasebench {' '.join(a).replace(D, 'D')}  | {out.strip().splitlines()[-1][:160] if out.strip() else ''}")
        if rc not in (0, 1, 2) or raw_error:
            last = out.strip().splitlines()[-1][:200] if out.strip() else ""
            failed.append(f"  exit {rc}: phasebench {' '.join(a).replace(D, 'D')}  | {last}")
    print(f"fuzz-cli: {len(seen)} cases, {len(failed)} failed")
    for f in failed:
        print(f)
    if exit1:  # failures, not usage errors: each should be a real failure of the work, not bad input
        print(f"fuzz-cli: {len(exit1)} case(s) exited 1 (a failure, not bad usage):")
        for f in exit1:
            print(f)
    subprocess.run(["rm", "-rf", D])
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
