#!/usr/bin/env python3
"""What a solve costs on the instruction sets posekit ships for.

    python3 scripts/arm_report.py            print the report
    python3 scripts/arm_report.py --write    and replace BENCHMARKS.md's section
                                             (between <!-- arm:begin --> and <!-- arm:end -->)
    python3 scripts/arm_report.py --check    CI: posekit's f32 code on the M4 calls no
                                             soft-float f64 routine; the solve is under 64 KiB

It builds the kernels of examples/firmware-m4/src/kernels.rs for the Cortex-M4F (the firmware
crate's `insn-count` binary), for aarch64 and for the host (the example `insn_count`), and counts
the instructions each kernel executes:
- M4 and aarch64: QEMU (`-singlestep -d exec,nochain`, QEMU 7.2's spelling) logs one line per
  executed instruction into a FIFO; the lines between entering `posekit_marker_begin` and
  entering `posekit_marker_end` are counted, and the `empty` kernel's count (the markers and the
  dispatch) is subtracted;
- x86-64: valgrind's callgrind, collecting inside `kernels::timed` only, one run per kernel,
  minus the `empty` kernel.
Then the firmware's code size at opt-level "s" and 3, the soft-float routines the f32 code calls,
and the f32-against-f64 accuracy table (host; the f32 arithmetic is IEEE on every target: the
digests printed by the M4, aarch64 and x86-64 runs are compared).
Needs: qemu-system-arm, qemu-user, gcc-aarch64-linux-gnu, valgrind, rustup's llvm-tools.
"""
import os
import re
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FW = ROOT / "examples" / "firmware-m4"
sys.path.insert(0, str(ROOT / "scripts"))
import elf  # noqa: E402

M4_QEMU = ["qemu-system-arm", "-cpu", "cortex-m4", "-machine", "mps2-an386", "-nographic", "-monitor", "none",
           "-serial", "none", "-semihosting-config", "enable=on,target=native"]
A64_QEMU = ["qemu-aarch64", "-L", "/usr/aarch64-linux-gnu"]
KERNEL_ROWS = [
    ("rotation_compose", "rotation composition (3x3 matrices)"),
    ("quaternion_compose", "rotation composition (quaternions)"),
    ("project_100", "project 100 points (pose, Brown-Conrady, K)"),
    ("dlt_20", "DLT, N = 20"),
    ("linear_t1_20", "the patent's linear T1, N = 20"),
    ("solve_20", "**whole solve, N = 20** (T1 + fixed-J GN + polish)"),
    ("solve_100", "whole solve, N = 100"),
    ("gn_fixed_iteration", "one fixed-Jacobian GN iteration, N = 100"),
    ("lm_iteration", "one updated-Jacobian LM iteration, N = 100"),
    ("p3p", "P3P (one triple, all solutions)"),
    ("ransac_100_30pct", "RANSAC, N = 100, 30 % outliers (+ final solve)"),
    ("square_marker", "square marker, both poses (IPPE for squares)"),
    ("track_marker_frame", "one tracker frame on the marker (branches, refinement)"),
]


def run(cmd, cwd=ROOT, **kw):
    print("+", " ".join(str(c) for c in cmd), file=sys.stderr)
    return subprocess.run(cmd, cwd=cwd, check=True, **kw)


def parse_digests(text):
    """{(scalar, kernel): digest string}, and the RANSAC line per scalar."""
    d = {(m[1], m[2]): m[3] for m in re.finditer(r"^digest (\w+) (\w+) (\S+)$", text, re.M)}
    r = {m[1]: (int(m[2]), int(m[3])) for m in re.finditer(r"^ransac (\w+) trials (\d+) inliers (\d+)$", text, re.M)}
    return d, r


def count_trace(cmd, begin, end, width):
    """Runs `cmd` with QEMU's exec trace into a FIFO; returns (stdout, [instructions per interval])."""
    tb = f"/{begin:0{width}x}/".encode()
    te = f"/{end:0{width}x}/".encode()
    counts = []
    with tempfile.TemporaryDirectory() as d:
        fifo = os.path.join(d, "trace")
        os.mkfifo(fifo)

        def reader():
            on, n = False, 0
            with open(fifo, "rb", buffering=0) as f:
                rest = b""
                while True:
                    chunk = f.read(1 << 22)
                    if not chunk:
                        break
                    buf = rest + chunk
                    cut = buf.rfind(b"\n") + 1
                    buf, rest = buf[:cut], buf[cut:]
                    pos = 0
                    while True:
                        i = buf.find(te if on else tb, pos)
                        if i < 0:
                            if on:
                                n += buf.count(b"\n", pos)
                            break
                        line = buf.rfind(b"\n", 0, i) + 1
                        if on:
                            # Lines from the begin marker's first instruction up to, not
                            # including, the end marker's first.
                            n += buf.count(b"\n", pos, line)
                            counts.append(n)
                            on = False
                        else:
                            on, n = True, 0
                        pos = line

        t = threading.Thread(target=reader)
        t.start()
        out = subprocess.run(cmd[:1] + ["-singlestep", "-d", "exec,nochain", "-D", fifo] + cmd[1:],
                             check=True, capture_output=True, text=True, timeout=3600).stdout
        t.join()
    return out, counts


def qemu_counts(label, cmd, binary, width):
    """Counts per (scalar, kernel) for a QEMU target, the empty kernel subtracted."""
    plain = subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=600).stdout
    begin = int(re.search(r"^marker_begin (0x[0-9a-f]+)$", plain, re.M)[1], 16) & ~1
    end = int(re.search(r"^marker_end (0x[0-9a-f]+)$", plain, re.M)[1], 16) & ~1
    sym = elf.Elf(binary).symbol("posekit_marker_begin")
    if width == 8 and sym != begin:
        raise SystemExit(f"{label}: printed marker {begin:#x} is not the symbol's {sym:#x}")
    print(f"{label}: tracing (this takes a minute)", file=sys.stderr)
    out, counts = count_trace(cmd, begin, end, width)
    if out != plain:
        raise SystemExit(f"{label}: the traced run printed something else than the plain run")
    names = [m[2] for m in re.finditer(r"^digest (\w+) (\w+) ", out, re.M)]
    scalars = [m[1] for m in re.finditer(r"^digest (\w+) (\w+) ", out, re.M)]
    if len(counts) != len(names):
        raise SystemExit(f"{label}: {len(counts)} intervals for {len(names)} kernels")
    raw = {(s, n): c for s, n, c in zip(scalars, names, counts)}
    return finish(raw), parse_digests(out)


def finish(raw):
    """Subtracts the empty kernel; derives the per-iteration rows."""
    out = {}
    for s in ("f32", "f64"):
        base = raw[(s, "empty")]
        for (s2, n), c in raw.items():
            if s2 == s:
                out[(s, n)] = c - base
        out[(s, "gn_fixed_iteration")] = raw[(s, "gn_fixed_2_iterations_100")] - raw[(s, "gn_fixed_1_iteration_100")]
        out[(s, "lm_iteration")] = raw[(s, "lm_2_iterations_100")] - raw[(s, "lm_1_iteration_100")]
    return out


def callgrind_counts(binary):
    names = re.findall(r'^\s*"(\w+)",$', (FW / "src" / "kernels.rs").read_text().split("pub const NAMES")[1].split("];")[0], re.M)
    raw, digests = {}, {}
    with tempfile.TemporaryDirectory() as d:
        for s in ("f32", "f64"):
            for k, n in enumerate(names):
                f = os.path.join(d, f"cg.{s}.{k}")
                p = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={f}", "--collect-atstart=no",
                                    "--toggle-collect=*kernels::timed*", str(binary), "only", s, str(k)],
                                   check=True, capture_output=True, text=True,
                                   # callgrind loses count of the refinement pass's AVX2 copy:
                                   # count the baseline copy (the same bits).
                                   env={**os.environ, "POSEKIT_NO_AVX2": "1"})
                digests.update(parse_digests(p.stdout)[0])
                text = Path(f).read_text()
                m = re.search(r"^(?:summary|totals): (\d+)", text, re.M)
                raw[(s, n)] = int(m[1])
    return finish(raw), (digests, {})


def cargo_build_fw(profile, binary):
    args = ["cargo", "build", "--bin", binary]
    args += ["--release"] if profile == "release" else ["--profile", profile]
    run(args, cwd=FW, capture_output=True)
    return FW / "target" / "thumbv7em-none-eabihf" / profile / binary


def objdump():
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True, check=True).stdout.strip()
    host = re.search(r"^host: (\S+)$", subprocess.run(["rustc", "-vV"], capture_output=True, text=True).stdout, re.M)[1]
    return Path(sysroot) / "lib" / "rustlib" / host / "bin" / "llvm-objdump"


def soft_double_callers(binary):
    """{function: set of soft-double routines it calls} (f64 emulation on the M4)."""
    dis = subprocess.run([str(objdump()), "-d", "--no-show-raw-insn", "-C", str(binary)], capture_output=True,
                         text=True, check=True).stdout
    callers, fn = {}, None
    for line in dis.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if m:
            fn = m[1]
            continue
        m = re.search(r"\tbl?\t.*<(__aeabi_d\w+|__aeabi_[fil]2d|__aeabi_ul2d|__\w+df\d)>", line)
        if m and fn and not fn.startswith(("__aeabi", "compiler_builtins")):
            callers.setdefault(fn, set()).add(m[1])
    return callers


def short(fn):
    fn = re.sub(r"::h[0-9a-f]{16}$", "", fn)
    return fn.replace("$LT$", "<").replace("$GT$", ">")


def check():
    """CI's part: no soft-float f64 in posekit's f32 code on the M4, the solve under 64 KiB."""
    ok = True
    for binary in ("solve-only", "firmware"):
        path = cargo_build_fw("release", binary)
        ours = sorted(short(f) for f in soft_double_callers(path) if "pose_core" in f)
        if ours:
            ok = False
            print(f"{binary}: posekit's f32 code calls soft-float f64 routines: {', '.join(ours)}")
        text = elf.Elf(path).size(".text")
        print(f"{binary}: .text {text:,} bytes, no soft-float f64 in posekit's code: {not ours}")
        if binary == "solve-only" and text >= 65536:
            ok = False
            print(f"{binary}: .text is not under 64 KiB")
    sys.exit(0 if ok else 1)


def main():
    if "--check" in sys.argv:
        check()
    write = "--write" in sys.argv
    # The M4.
    m4_bin = cargo_build_fw("release", "insn-count")
    m4, (m4_dig, m4_ransac) = qemu_counts("M4", M4_QEMU + ["-kernel", str(m4_bin)], m4_bin, 8)
    # aarch64 (user mode) and the host.
    run(["cargo", "build", "--release", "--example", "insn_count", "--target", "aarch64-unknown-linux-gnu"],
        capture_output=True)
    a64_bin = ROOT / "target" / "aarch64-unknown-linux-gnu" / "release" / "examples" / "insn_count"
    a64, (a64_dig, a64_ransac) = qemu_counts("aarch64", A64_QEMU + [str(a64_bin)], a64_bin, 16)
    run(["cargo", "build", "--release", "--example", "insn_count"], capture_output=True)
    x86_bin = ROOT / "target" / "release" / "examples" / "insn_count"
    x86, (x86_dig, _) = callgrind_counts(x86_bin)

    lines = []
    lines.append("Executed instructions per kernel, counted exactly under emulation "
                 "(`python3 scripts/arm_report.py --write`; kernels in `examples/firmware-m4/src/kernels.rs`, "
                 "0.5 px noise, the same scenes on every target). M4: `qemu-system-arm -machine mps2-an386`, "
                 "thumbv7em-none-eabihf, opt-level \"s\" + LTO (the firmware profile); aarch64: `qemu-aarch64`, "
                 "release; x86-64: callgrind, release. f64 on the M4 is software floating point.")
    lines.append("")
    lines.append("| kernel | M4 f32 | M4 f64 (soft) | aarch64 f32 | aarch64 f64 | x86-64 f32 | x86-64 f64 |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|")
    for key, label in KERNEL_ROWS:
        row = [m4[("f32", key)], m4[("f64", key)], a64[("f32", key)], a64[("f64", key)], x86[("f32", key)],
               x86[("f64", key)]]
        lines.append(f"| {label} | " + " | ".join(f"{v:,}" for v in row) + " |")
    t, i = m4_ransac.get("f32", (0, 0))
    t64, i64 = m4_ransac.get("f64", (0, 0))
    lines.append("")
    target = m4[("f32", "solve_20")]
    lines.append(f"Target: the f32 solve at N = 20 in at most 200,000 instructions on the M4: "
                 f"**{target:,}** ({'met' if target <= 200_000 else 'missed'}). "
                 f"f64 costs {m4[('f64', 'solve_20')] / target:.1f}x that on the M4 (software floating point), "
                 f"{a64[('f64', 'solve_20')] / a64[('f32', 'solve_20')]:.2f}x on aarch64. "
                 f"RANSAC ran {t} trials and kept {i} of 100 points in f32 ({t64} and {i64} in f64).")
    # Same numbers everywhere?
    same = sum(1 for k, v in m4_dig.items() if a64_dig.get(k) == v and x86_dig.get(k) == v)
    differ = sorted(f"{k[1]} {k[0]}" if isinstance(k, tuple) else str(k)
                    for k, v in m4_dig.items() if not (a64_dig.get(k) == v and x86_dig.get(k) == v))
    lines.append(f"Each kernel prints a digest of its result: {same} of the {len(m4_dig)} digests "
                 f"(f32 and f64) are bit-identical on the M4, aarch64 and x86-64"
                 + (f" (not: {', '.join(differ)})." if differ else "."))
    lines.append("")

    # Code size.
    lines.append("Code size of the M4 firmware (bytes; `.data` and `.bss` are 0 to 8: every buffer is on the stack):")
    lines.append("")
    lines.append("| binary | opt-level | .text | .rodata |")
    lines.append("|---|---|---:|---:|")
    sizes = {}
    for binary, what in [("solve-only", "undistortion + the whole solve, f32"),
                         ("firmware", "the pipeline (solve and RANSAC) with number formatting")]:
        for profile, level in [("release", '"s"'), ("release-o3", "3")]:
            e = elf.Elf(cargo_build_fw(profile, binary))
            sizes[(binary, level)] = e.size(".text")
            lines.append(f"| `{binary}` ({what}) | {level} | {e.size('.text'):,} | {e.size('.rodata'):,} |")
    so = sizes[("solve-only", '"s"')]
    lines.append("")
    lines.append(f"Target: the solve under 64 KiB of `.text`: {so:,} bytes ({so / 1024:.1f} KiB, "
                 f"{'met' if so < 65536 else 'missed'}).")
    callers = soft_double_callers(FW / "target" / "thumbv7em-none-eabihf" / "release" / "solve-only")
    ours = sorted(short(f) for f in callers if "pose_core" in f)
    libm = sorted({short(f).split("::")[-1] for f in callers if "libm" in f})
    lines.append(f"Soft-float f64 routines called by the f32 solve: from posekit's code, "
                 f"{'none' if not ours else ', '.join(ours)}; from the `libm` crate's f32 functions "
                 f"({', '.join(libm) if libm else 'none'}), which evaluate in double to round correctly.")
    lines.append("")

    # Accuracy.
    acc = subprocess.run(["cargo", "run", "--release", "-q", "--example", "insn_count", "--", "accuracy"], cwd=ROOT,
                         check=True, capture_output=True, text=True).stdout
    lines.append("f32 against f64 on the same 200 scenes per row (`cargo run --release --example insn_count -- "
                 "accuracy`; rotation errors against the truth in degrees; |f32 - f64| between the two estimates):")
    lines.append("")
    lines.append("| scenes | f64 median | f32 median | f64 95th pct | f32 95th pct | f32-f64 median (deg) | f32-f64 max (deg) | f32-f64 max translation (rel) | failures f64/f32 |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for line in acc.splitlines():
        if line.startswith("accuracy | "):
            lines.append("| " + line[len("accuracy | "):] + " |")
    text = "\n".join(lines)
    print(text)
    if write:
        bm = ROOT / "BENCHMARKS.md"
        s = bm.read_text()
        b, e = "<!-- arm:begin -->", "<!-- arm:end -->"
        if b not in s:
            s += f"\n## ARM: instruction counts, code size, f32 accuracy\n\n{b}\n{e}\n"
        head, rest = s.split(b, 1)
        _, tail = rest.split(e, 1)
        bm.write_text(f"{head}{b}\n{text}\n{e}{tail}")
        print("BENCHMARKS.md updated", file=sys.stderr)


if __name__ == "__main__":
    main()
