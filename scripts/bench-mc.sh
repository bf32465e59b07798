#!/usr/bin/env bash
# Monte Carlo packer benchmarks: runs bench_mc_pack (bench/mc_pack.cpp) over the cases below and
# writes the tables into docs/mc.md between the "mc-bench" markers (never edit them by hand).
#
#   scripts/bench-mc.sh [--quick|--full|...] [--build DIR] [--threads T] [--doc FILE]
#
#   --doc FILE  write the tables into FILE (a copy of docs/mc.md with the same markers) instead of
#            docs/mc.md: for a check of the script on a busy machine whose figures are not to be kept.
#
#   --quick  (default) N = 1000 for the option tables, spheres up to 10 000, presets at 1000;
#            writes the block between the "mc-bench" markers
#   --full   the long runs, between the "mc-bench-full" markers: time to converge vs N = 1000,
#            10 000, 100 000 for spheres and every preset (kappa = 0.05 up to 10 000 and spheres at
#            100 000; kappa = 0.2 for every shape at 1000 and 100 000), the PackingGeneration
#            target (phi 0.655 at N = 10 000) at slower growth rates, 1 vs 2 threads.
#   --full-more  between the "mc-bench-full-more" markers: 1 vs 2 threads and the presets at
#            N = 100 000 (kappa = 0.2), the --full runs that did not fit in one session.
#   --presets-100k  between the "mc-bench-100k" markers: spheres and the four presets at
#            N = 100 000 at the recommended kappa = 0.05 (about 100 s CPU for the spheres, 3-4x that
#            per preset); each row is written as soon as its run ends.
#   --ratio  between the "mc-bench-ratio" markers: the non-sphere / sphere cost at N = 1000 and
#            10 000, one thread, kappa = 0.05, centre-of-mass split (`bench_mc_pack run --shape S
#            --n N --split com --growth-rate 0.05 --threads 1`); median of 3 runs at N = 1000
#            (BENCH_MC_REPEATS overrides), 1 at 10 000 (BENCH_MC_REPEATS_10K); CPU and wall time.
#   --speedup  between the "mc-bench-speedup" markers: wall and CPU time with 1 and 2 threads for
#            10 000 and 100 000 spheres and 10 000 prolate spheroids (kappa = 0.05), with a check
#            that both thread counts give the same phi, final overlap and sweeps.
# OpenMP threads wait passively (OMP_WAIT_POLICY=passive): on a shared machine a spinning thread
# burns its time slice while its partner waits for a core (measured: 2 threads, 1000 spheres,
# 207 s wall with active waiting, 5 s passive).
# The binary and its libraries are copied first, so a rebuild during a long run cannot mix versions.
# Inputs for the PackingGeneration comparison are written by /work/shared/peers/mc/gen_input.py
# (the very same log-normal diameters its figures were measured on); without that script the
# comparison rows are skipped.
set -euo pipefail
# GRAINPACK_ROOT: the work tree, for a copy of this script run from elsewhere (a long run from a
# copy is safe against edits of the script while it runs).
here="${GRAINPACK_ROOT:-$(cd "$(dirname "$0")/.." && pwd)}"
mode=quick
build="$here/build"
threads=1
doc="$here/docs/mc.md"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) mode=quick ;;
    --full) mode=full ;;
    --full-more) mode=full-more ;;
    --presets-100k) mode=presets-100k ;;
    --ratio) mode=ratio ;;
    --speedup) mode=speedup ;;
    --build) build="$2"; shift ;;
    --threads) threads="$2"; shift ;;
    --doc) doc="$2"; shift ;;
    *) echo "usage: $0 [--quick|--full|--full-more|--presets-100k|--ratio|--speedup] [--build DIR] [--threads T] [--doc FILE]" >&2; exit 2 ;;
  esac
  shift
done
bin="$build/bench/bench_mc_pack"
[[ -x "$bin" ]] || { echo "bench-mc: $bin not found (configure with -DGRAINPACK_BUILD_BENCH=ON and build bench_mc_pack)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/bin"
cp "$bin" "$work/bin/"
for lib in $(ldd "$bin" | awk '/libgrainpack/ {print $3}'); do cp "$lib" "$work/bin/"; done
bin="$work/bin/bench_mc_pack"
export LD_LIBRARY_PATH="$work/bin${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export OMP_WAIT_POLICY=passive
commit="$(git -C "$here" rev-parse --short HEAD)"
if [[ -n "$(git -C "$here" status --porcelain -- packing bench/mc_pack.cpp geometry/src geometry/include)" ]]; then
  commit="$commit + uncommitted changes"
fi
gen=/work/shared/peers/mc/gen_input.py
if [[ -f "$gen" ]]; then
  for n in 1000 10000; do
    python3 "$gen" "$work/poly$n" $n poly >/dev/null
    python3 "$gen" "$work/mono$n" $n mono >/dev/null
  done
fi
export BENCH_MC_BIN="$bin" BENCH_MC_WORK="$work" BENCH_MC_MODE="$mode" BENCH_MC_THREADS="$threads" \
  BENCH_MC_DOC="$doc" BENCH_MC_CMD="scripts/bench-mc.sh --$mode --threads $threads" BENCH_MC_COMMIT="$commit"
python3 - <<'PY'
import json, os, subprocess, time, math, datetime, platform

bin_ = os.environ["BENCH_MC_BIN"]; work = os.environ["BENCH_MC_WORK"]; mode = os.environ["BENCH_MC_MODE"]
threads = os.environ["BENCH_MC_THREADS"]; doc = os.environ["BENCH_MC_DOC"]; cmd = os.environ["BENCH_MC_CMD"]
commit = os.environ["BENCH_MC_COMMIT"]
marker = {"full": "mc-bench-full", "full-more": "mc-bench-full-more", "presets-100k": "mc-bench-100k", "ratio": "mc-bench-ratio", "speedup": "mc-bench-speedup"}.get(mode, "mc-bench")

def run(**kw):
    args = [bin_, "run", "--threads", str(kw.pop("threads", threads))]
    for k, v in kw.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    t0 = time.time()
    p = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    r = json.loads(out.strip().splitlines()[-1])
    r["cpu"] = ru.ru_utime + ru.ru_stime
    r["wall"] = time.time() - t0
    print("bench-mc:", " ".join(args[2:]), "->", "phi %.4f sweeps %d wall %.2f s cpu %.2f s" % (r["phi"], r["sweeps"], r["wall"], r["cpu"]), flush=True)
    return r

def flush():
    # Rewrite the generated block after every section, so an interrupted run still leaves tables.
    text = open(doc).read()
    begin, end = "<!-- %s:begin -->" % marker, "<!-- %s:end -->" % marker
    i, j = text.index(begin), text.index(end)
    text = text[: i + len(begin)] + "\n" + "\n\n".join(sections) + "\n" + text[j:]
    open(doc, "w").write(text)

def fmt(r, keys):
    cells = []
    for k in keys:
        v = r[k]
        if k == "phi": cells.append("%.4f" % v)
        elif k in ("mean_overlap", "max_overlap", "tolerance"): cells.append("%.1e" % v)
        elif k in ("seconds", "cpu", "wall"): cells.append("%.2f" % v)
        elif k == "converged": cells.append("yes" if v else "**no**")
        else: cells.append(str(v))
    return "| " + " | ".join(cells) + " |"

rec = dict(split="com", combine="sum", rotation="normalised")
sections = []
load = os.getloadavg()[0]
sections.append("Generated by `%s` on %s UTC at commit %s; machine: %s, %d cores (%s), **shared** with other jobs, "
                "load average at start %.1f; runs one at a time; threads %s unless a column says otherwise; OMP_WAIT_POLICY=passive. "
                "Times: `wall` is the whole process, `cpu` its user+system CPU time (the machine is shared; "
                "when wall > cpu/threads the run waited for a core, so compare `cpu`)." %
                (cmd, datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"), commit, platform.processor() or platform.machine(),
                 os.cpu_count(), platform.platform(), load, threads))
flush()

def slope(pts):
    # least-squares exponent b of y = a N^b over the points (N, y)
    xs = [math.log(n) for n, _ in pts]; ys = [math.log(y) for _, y in pts]
    mx = sum(xs) / len(xs); my = sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)

def threads_table(cases, reuse=None):
    # 1 vs 2 threads, one section: each (shape, N) run with --threads 1 and --threads 2 at kappa = 0.05
    # and the recommended options. The result must not depend on the thread count (bitwise; the test
    # McRun.DeterministicForSeedAndThreads compares every pose with memcmp); here phi, the final mean
    # overlap and the sweeps are compared as doubles. `reuse` maps (shape, N) to a result already
    # measured with the same options (used if it ran on one thread).
    rows = []
    head = ("### 1 vs 2 threads (κ = 0.05, centre-of-mass split; the same run with `--threads 1` and `--threads 2`, OMP_WAIT_POLICY=passive)\n\n"
            "| shape | N | threads | φ (12 digits) | final mean overlap | sweeps | cpu s | wall s | speed-up (wall) | same result |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n")
    sections.append(head)
    idx = len(sections) - 1
    for sh, n in cases:
        one = (reuse or {}).get((sh, n))
        if not one or one["threads"] != 1:
            one = run(shape=sh, n=n, growth_rate=0.05, threads=1, **rec)
        two = run(shape=sh, n=n, growth_rate=0.05, threads=2, **rec)
        same = one["phi"] == two["phi"] and one["mean_overlap"] == two["mean_overlap"] and one["sweeps"] == two["sweeps"]
        for r in [one, two]:
            rows.append("| %s | %d | %d | %.12f | %.6e | %d | %.1f | %.1f | %s | %s |" % (
                sh, n, r["threads"], r["phi"], r["mean_overlap"], r["sweeps"], r["cpu"], r["wall"],
                "%.2f" % (one["wall"] / r["wall"]) if r is two else "", ("yes" if same else "**no**") if r is two else ""))
        sections[idx] = head + "\n".join(rows)
        flush()

def full():
    shapes = ["sphere", "prolate", "oblate", "carrot", "half-dome"]
    # Series at kappa = 0.05 (recommended) and kappa = 0.2 (fast); the 100 000 non-spheres only at the fast rate.
    # The 100 000 non-spheres (the longest runs) go last, after the PackingGeneration and thread tables.
    plan = [(0.05, sh, n) for n in [1000, 10000] for sh in shapes] + [(0.05, "sphere", 100000)] + \
           [(0.2, sh, 1000) for sh in shapes] + [(0.2, "sphere", 100000)]
    late = [(0.2, sh, 100000) for sh in shapes[1:]]
    res = {}
    rows = []
    head = ("### Time to converge vs N (log-normal σ = 0.25, seed 20240611, centre-of-mass split, sum, normalised rotation, tolerance 1e-4)\n\n"
            "| κ | shape | N | converged | φ | sweeps | cpu s | wall s | cpu ms per sweep | cpu µs per particle-sweep | narrow-phase queries per sweep |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n")
    def table():
        lines = []
        for kappa in [0.05, 0.2]:
            for sh in shapes:
                pts = sorted((n, r) for (k, s_, n), r in res.items() if k == kappa and s_ == sh)
                if len(pts) >= 2:
                    b_tot = slope([(n, r["cpu"]) for n, r in pts])
                    b_sw = slope([(n, r["cpu"] / max(1, r["sweeps"])) for n, r in pts])
                    lines.append("* κ = %g, %s (N = %s): total cpu ∝ N^%.2f, cpu per sweep ∝ N^%.2f" %
                                 (kappa, sh, " / ".join(str(n) for n, _ in pts), b_tot, b_sw))
        for kappa in [0.05, 0.2]:
            for n in [1000, 10000, 100000]:
                base = res.get((kappa, "sphere", n))
                if not base: continue
                ratios = ["%s %.1f×" % (sh, res[(kappa, sh, n)]["cpu"] / base["cpu"]) for sh in shapes[1:] if (kappa, sh, n) in res]
                if ratios:
                    lines.append("* cpu time / sphere cpu time at κ = %g, N = %d: %s" % (kappa, n, ", ".join(ratios)))
        return head + "\n".join(rows) + "\n\n" + "\n".join(lines)
    sections.append(table())
    idx_scaling = len(sections) - 1
    def scaling(cases):
      for kappa, sh, n in cases:
        r = run(shape=sh, n=n, growth_rate=kappa, **rec)
        res[(kappa, sh, n)] = r
        rows.append("| %g | %s | %d | %s | %.4f | %d | %.1f | %.1f | %.2f | %.2f | %.0f |" % (
            kappa, sh, n, "yes" if r["converged"] else "**no**", r["phi"], r["sweeps"], r["cpu"], r["wall"],
            1e3 * r["cpu"] / max(1, r["sweeps"]), 1e6 * r["cpu"] / max(1, r["sweeps"]) / n,
            r["contact_queries"] / max(1, r["sweeps"])))
        sections[idx_scaling] = table()
        flush()
    scaling(plan)

    # PackingGeneration's phi = 0.655 at N = 10 000 (its FBA gamma = 1e-4: 0.6555 in 39.2 s wall, 38.3 s loop cpu)
    rows2 = []
    head2 = ("### Reaching PackingGeneration's φ at N = 10 000 (its diameters, `gen_input.py` poly; peer: FBA γ = 1e-4 φ 0.6555 in 39.2 s wall / 38.3 s loop CPU, "
             "FBA γ = 1e-3 φ 0.6241 in 6.5 s, single-threaded)\n\n"
             "| κ | mass split | converged | φ | sweeps | cpu s | wall s |\n|---|---|---|---|---|---|---|\n")
    sections.append(head2)
    idx = len(sections) - 1
    if os.path.isdir(os.path.join(work, "poly10000")):
        for kappa, split in [(0.05, "com"), (0.03, "com"), (0.02, "com")]:
            r = run(diameters=os.path.join(work, "poly10000", "diameters.txt"), growth_rate=kappa, split=split, combine="sum", rotation="normalised")
            rows2.append("| %g | %s | %s | %.4f | %d | %.1f | %.1f |" % (kappa, r["split"], "yes" if r["converged"] else "**no**", r["phi"], r["sweeps"], r["cpu"], r["wall"]))
            sections[idx] = head2 + "\n".join(rows2)
            flush()

    # The 1-thread runs of the scaling series are reused (the same options at kappa = 0.05).
    threads_table([("sphere", 10000), ("prolate", 10000)], reuse={(s_, n): r for (k, s_, n), r in res.items() if k == 0.05})
    scaling(late)

def full_more():
    shapes = ["prolate", "oblate", "carrot", "half-dome"]
    threads_table([("sphere", 10000), ("prolate", 10000)])
    # The sphere reference at kappa = 0.2, N = 100 000 from the --full block (same commit series).
    import re
    sphere100k = None
    m = re.search(r"\| 0\.2 \| sphere \| 100000 \| [^|]+\| [^|]+\| [^|]+\| ([0-9.]+) \|", open(doc).read())
    if m: sphere100k = float(m.group(1))
    res = {}
    rows = []
    head = ("### Presets at N = 100 000 (κ = 0.2, the fast growth rate: the recommended κ = 0.05 did not fit in the session; log-normal σ = 0.25, centre-of-mass split, tolerance 1e-4)\n\n"
            "| shape | N | converged | φ | sweeps | cpu s | wall s | cpu ms per sweep | cpu µs per particle-sweep |\n|---|---|---|---|---|---|---|---|---|\n")
    sections.append(head)
    idx = len(sections) - 1
    for sh in shapes:
        for n in [1000, 100000]:
            r = run(shape=sh, n=n, growth_rate=0.2, **rec)
            res[(sh, n)] = r
            rows.append("| %s | %d | %s | %.4f | %d | %.1f | %.1f | %.2f | %.2f |" % (sh, n, "yes" if r["converged"] else "**no**", r["phi"], r["sweeps"], r["cpu"], r["wall"],
                        1e3 * r["cpu"] / max(1, r["sweeps"]), 1e6 * r["cpu"] / max(1, r["sweeps"]) / n))
            lines = []
            for s_ in shapes:
                if (s_, 1000) in res and (s_, 100000) in res:
                    a, b = res[(s_, 1000)], res[(s_, 100000)]
                    lines.append("* %s (N = 1000 / 100000): total cpu ∝ N^%.2f, cpu per sweep ∝ N^%.2f%s" % (
                        s_, slope([(1000, a["cpu"]), (100000, b["cpu"])]),
                        slope([(1000, a["cpu"] / a["sweeps"]), (100000, b["cpu"] / b["sweeps"])]),
                        ("; %.1f× the sphere cpu time at N = 100 000 (sphere row of the --full block, %.1f s)" % (b["cpu"] / sphere100k, sphere100k)) if sphere100k else ""))
            sections[idx] = head + "\n".join(rows) + "\n\n" + "\n".join(lines)
            flush()

def presets_100k():
    # The recommended growth rate at N = 100 000 for every shape, spheres first (the reference of the
    # ratio column, measured in the same run and commit).
    shapes = ["sphere", "prolate", "oblate", "carrot", "half-dome"]
    rows = []
    head = ("### Every shape at N = 100 000, κ = 0.05 (log-normal σ = 0.25, seed 20240611, centre-of-mass split, sum, normalised rotation, tolerance 1e-4)\n\n"
            "| shape | N | converged | φ | sweeps | growths | cpu s | wall s | cpu ms per sweep | cpu µs per particle-sweep | cpu / sphere cpu |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n")
    sections.append(head)
    idx = len(sections) - 1
    sphere = None
    for sh in shapes:
        r = run(shape=sh, n=100000, growth_rate=0.05, **rec)
        if sh == "sphere": sphere = r
        rows.append("| %s | %d | %s | %.4f | %d | %d | %.1f | %.1f | %.1f | %.2f | %s |" % (
            sh, r["n"], "yes" if r["converged"] else "**no**", r["phi"], r["sweeps"], r["growths"], r["cpu"], r["wall"],
            1e3 * r["cpu"] / max(1, r["sweeps"]), 1e6 * r["cpu"] / max(1, r["sweeps"]) / r["n"],
            "%.1f×" % (r["cpu"] / sphere["cpu"]) if sphere and sh != "sphere" else ""))
        sections[idx] = head + "\n".join(rows)
        flush()

def median(xs):
    xs = sorted(xs)
    k = len(xs) // 2
    return xs[k] if len(xs) % 2 else 0.5 * (xs[k - 1] + xs[k])

def ratio():
    shapes = ["sphere", "prolate", "oblate", "carrot", "half-dome"]
    reps = {1000: int(os.environ.get("BENCH_MC_REPEATS", "3")), 10000: int(os.environ.get("BENCH_MC_REPEATS_10K", "1"))}
    rows = []
    head = ("### Non-sphere / sphere cost (`bench_mc_pack run --shape S --n N --split com --growth-rate 0.05 --threads 1`; "
            "log-normal σ = 0.25, seed 20240611, sum, normalised rotation, tolerance 1e-4; median over the repeats)\n\n"
            "| N | shape | repeats | φ | sweeps | rebuilds | cpu s | wall s | cpu / sphere | wall / sphere | candidates per particle | solver queries per sweep | of which apart | rejected by last normal / centre line per sweep |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    sections.append(head)
    idx = len(sections) - 1
    for n in [1000, 10000]:
        base = None
        for sh in shapes:
            rs = [run(shape=sh, n=n, split="com", growth_rate=0.05, threads=1) for _ in range(reps[n])]
            r = dict(rs[0]); r["cpu"] = median([x["cpu"] for x in rs]); r["wall"] = median([x["wall"] for x in rs])
            if sh == "sphere": base = r
            sw = max(1, r["sweeps"])
            rows.append("| %d | %s | %d | %.4f | %d | %d | %.2f | %.2f | %s | %s | %.1f | %.0f | %.0f | %s |" % (
                n, sh, len(rs), r["phi"], r["sweeps"], r["rebuilds"], r["cpu"], r["wall"],
                "%.2f×" % (r["cpu"] / base["cpu"]) if sh != "sphere" else "1", "%.2f×" % (r["wall"] / base["wall"]) if sh != "sphere" else "1",
                r.get("candidate_pairs", 0) / sw / n, r["contact_queries"] / sw, r.get("solver_separated", 0) / sw,
                "%.0f / %.0f" % (r.get("rejected_previous_normal", 0) / sw, r.get("rejected_centre_line", 0) / sw) if sh != "sphere" else "–"))
            sections[idx] = head + "\n".join(rows)
            flush()

def speedup():
    threads_table([("sphere", 10000), ("prolate", 10000), ("sphere", 100000)])

# Modes that write one section each, then stop; the default (--quick) goes on below.
single = {"ratio": ratio, "speedup": speedup, "presets-100k": presets_100k, "full-more": full_more, "full": full}
if mode in single:
    single[mode]()
    flush()
    print("bench-mc: wrote", doc)
    raise SystemExit(0)

# D. versus PackingGeneration, same diameters
peer = {("poly", 1000): "FBA γ=1e-4: φ 0.6553 in 3.34 s; FBA γ=1e-3: 0.6288 in 0.44 s",
        ("mono", 1000): "FBA γ=1e-4: φ 0.6397 in 3.67 s; FBA γ=1e-3: 0.6150 in 0.44 s",
        ("poly", 10000): "FBA γ=1e-4: φ 0.6555 in 39.2 s; FBA γ=1e-3: 0.6241 in 6.49 s",
        ("mono", 10000): "FBA γ=1e-4: φ 0.6375 in 36.5 s; FBA γ=1e-3: 0.6147 in 5.25 s"}
rows = []
if os.path.isdir(os.path.join(work, "poly1000")):
    for n in [1000, 10000]:
        for kind in ["poly", "mono"]:
            for kappa in [0.2, 0.05]:
                r = run(diameters=os.path.join(work, "%s%d" % (kind, n), "diameters.txt"), growth_rate=kappa, **rec)
                rows.append(fmt(dict(r, kind=kind, kappa=kappa, peer=peer[(kind, n)]), ["n", "kind", "kappa", "converged", "phi", "sweeps", "wall", "cpu", "peer"]))
    sections.append("### Side by side with PackingGeneration on the same diameters (`gen_input.py`, seed 20240611; peer figures: /work/shared/peers/mc.md, wall s, single-threaded)\n\n"
                    "| N | set | κ | converged | φ | sweeps | wall s | cpu s | PackingGeneration (its table) |\n|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))
    flush()

# E. scaling
rows = []
series = {}
ns = [1000, 10000] + ([100000] if mode == "full" else [])
for shape in ["sphere", "prolate", "oblate", "carrot", "half-dome"]:
    for n in (ns if shape == "sphere" else ([1000, 10000] if mode == "full" else [1000])):
        r = run(shape=shape, n=n, **rec)
        series.setdefault(shape, []).append((n, r["wall"], r["cpu"]))
        rows.append(fmt(dict(r, per_sweep_us=("%.2f" % (1e6 * r["cpu"] / max(1, r["sweeps"]) / n))), ["shape", "n", "converged", "phi", "sweeps", "wall", "cpu", "per_sweep_us", "contact_failures"]))
lines = []
for shape, pts in series.items():
    if len(pts) >= 2:
        (n0, w0, c0), (n1, w1, c1) = pts[0], pts[-1]
        lines.append("* %s: time ∝ N^%.2f (cpu, N = %d → %d)" % (shape, math.log(c1 / c0) / math.log(n1 / n0), n0, n1))
sphere1k = dict((n, c) for n, _, c in series.get("sphere", []))
for shape, pts in series.items():
    for n, w, c in pts:
        if shape != "sphere" and n in sphere1k:
            lines.append("* %s at N = %d: %.1f × the sphere cpu time" % (shape, n, c / sphere1k[n]))
sections.append("### Time to converge vs N (log-normal, recommended options, tolerance 1e-4)\n\n"
                "| shape | N | converged | φ | sweeps | wall s | cpu s | cpu µs per particle-sweep | contact failures |\n|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n\n" + "\n".join(lines))
flush()

# A. formula choices
rows = []
for shape in ["sphere", "prolate"]:
    for split in ["spec", "com"]:
        for combine in ["sum", "average"]:
            rots = ["as_written", "normalised"] if shape != "sphere" else ["none"]
            for rot in rots:
                r = run(shape=shape, n=1000, split=split, combine=combine, rotation=rot, max_sweeps=20000)
                rows.append(fmt(r, ["shape", "split", "combine", "rotation", "converged", "phi", "sweeps", "growths", "wall", "cpu"]))
sections.append("### Formula choices (N = 1000, log-normal, periodic, tolerance 1e-4, growth rate 0.05, cap 20 000 sweeps)\n\n"
                "| shape | mass split | combine | rotation | converged | φ | sweeps | growths | wall s | cpu s |\n|---|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))
flush()

# B. growth rate
rows = []
for kappa in [0.5, 0.2, 0.1, 0.05, 0.02, 0.01]:
    for sigma in [0.0, 0.25]:
        r = run(shape="sphere", n=1000, sigma=sigma, growth_rate=kappa, **rec)
        rows.append(fmt(dict(r, kappa=kappa, set="mono" if sigma == 0 else "log-normal"), ["kappa", "set", "converged", "phi", "sweeps", "growths", "wall", "cpu"]))
sections.append("### Growth rate κ (spheres, N = 1000, centre-of-mass split, sum, tolerance 1e-4)\n\n"
                "| κ | set | converged | φ | sweeps | growths | wall s | cpu s |\n|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))
flush()

# C. tolerance
rows = []
for tol in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6]:
    r = run(shape="sphere", n=1000, tolerance=tol, **rec)
    rows.append(fmt(r, ["tolerance", "converged", "phi", "mean_overlap", "max_overlap", "sweeps", "wall", "cpu"]))
sections.append("### What accuracy costs: tolerance vs (time, φ) (log-normal spheres, N = 1000, recommended options)\n\n"
                "| tolerance | converged | φ | final mean overlap | final max overlap | sweeps | wall s | cpu s |\n|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))
flush()

flush()
print("bench-mc: wrote", doc)
PY
