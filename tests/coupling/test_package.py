#!/usr/bin/python3
"""The coupling library as an installed package (issue 20), checked the way an outside project
uses it: install into a temporary prefix, build examples/ there as a separate CMake project,
run the example solvers from it.

    test_package.py STEP BUILD_DIR SOURCE_DIR WORK_DIR

steps (ctest runs each as a test; `install` is the fixture the others need):
  install          cmake --install BUILD --prefix WORK/prefix; what landed (headers without
                   third-party includes that compile on their own, the SONAME, the CMake package,
                   pkg-config with the protocol version, the Python module); examples/ configured
                   and built against the prefix; spring_damper.c built by pkg-config alone
  examples         the C++, the C (and, where gfortran is, the Fortran) spring-damper under
                   `fsi run` (FSI_STRUCTURE_EXE) with the stand-in fluid: a damped oscillation
                   to m g / k, as the closed form has it
  conformance      `fsi conformance` on each example (C++, C, Fortran where built, Python), the
                   four side by side; conformance-NAME[,NAME] runs those named
  floating         heave_body.py in the floating-block scene (fluid_mps, coarse, narrow, short)
                   against structure_rigid in the same scene: the same draft within 1 %
Debian's python3 (numpy); no third-party module beyond it.
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys

STEP = sys.argv[1]
BUILD, SOURCE, WORK = (os.path.abspath(p) for p in sys.argv[2:5])
PREFIX = os.path.join(WORK, "prefix")
EXAMPLES = os.path.join(WORK, "examples-build")
PYPATH = os.path.join(PREFIX, "lib", "python3", "site-packages")


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def run(cmd, env=None, timeout=300, check=True, **kw):
    print("+", " ".join(cmd), flush=True)
    e = dict(os.environ, OMP_NUM_THREADS="1")
    e.update(env or {})
    r = subprocess.run(cmd, env=e, timeout=timeout, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, **kw)
    if check and r.returncode != 0:
        print(r.stdout)
        fail(f"exit {r.returncode}: {' '.join(cmd)}")
    return r


def protocol_version():
    text = open(os.path.join(SOURCE, "interface/include/fsi_interface/protocol.hpp")).read()
    return int(re.search(r"kProtocolVersion = (\d+)", text).group(1))


def install():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    run(["cmake", "--install", BUILD, "--prefix", PREFIX])
    inc = os.path.join(PREFIX, "include")
    headers = sorted(os.path.relpath(os.path.join(d, f), inc)
                     for d, _, fs in os.walk(inc) for f in fs)
    print("installed headers:", " ".join(headers))
    for need in ["fsi_coupling.h", "fsi_interface/protocol.hpp", "fsi_interface/wire.hpp",
                 "fsi/coupling/structure_endpoint.hpp", "fsi/case_file.hpp"]:
        if need not in headers:
            fail(f"{need} not installed")
    # No third-party header in the public ones: every include is the standard library's or ours.
    ours = set(headers)
    for h in headers:
        for m in re.finditer(r'#include\s*[<"]([^>"]+)[>"]', open(os.path.join(inc, h)).read()):
            name = m.group(1)
            if name in ours or "/" not in name and "." not in name or name in (
                    "stddef.h", "stdint.h"):
                continue
            fail(f"{h} includes {name}, not a standard or an installed header")
    # Each compiles with nothing but the prefix on the include path (one translation unit).
    tu = os.path.join(WORK, "all_headers.cc")
    with open(tu, "w") as f:
        f.writelines(f"#include <{h}>\n" for h in headers)
    run(["c++", "-std=c++17", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-I", inc, tu])
    run(["cc", "-std=c89", "-pedantic", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-I", inc,
         "-x", "c", os.path.join(inc, "fsi_coupling.h")])
    lib = os.path.join(PREFIX, "lib")
    soname = run(["readelf", "-d", os.path.join(lib, "libfsi_coupling.so")]).stdout
    if "Library soname: [libfsi_coupling.so.1]" not in soname:
        fail("libfsi_coupling.so has no SONAME libfsi_coupling.so.1:\n" + soname)
    # pkg-config: the version, the protocol version, and enough flags to build the C example.
    pc = {"PKG_CONFIG_PATH": os.path.join(lib, "pkgconfig")}
    pv = run(["pkg-config", "--variable=protocol_version", "fsi_coupling"], env=pc).stdout.strip()
    if pv != str(protocol_version()):
        fail(f"pkg-config protocol_version {pv}, protocol.hpp has {protocol_version()}")
    flags = run(["pkg-config", "--cflags", "--libs", "fsi_coupling"], env=pc).stdout.split()
    run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-o",
         os.path.join(WORK, "spring_damper_c_pkgconfig"),
         os.path.join(SOURCE, "examples/spring_damper.c"), *flags, "-lm",
         "-Wl,-rpath," + lib])
    # The CMake package: a separate project, configured against the prefix alone.
    r = run(["cmake", "-S", os.path.join(SOURCE, "examples"), "-B", EXAMPLES,
             "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_PREFIX_PATH=" + PREFIX])
    if f"protocol version {protocol_version()}" not in r.stdout:
        fail("the CMake package does not report fsi_coupling_PROTOCOL_VERSION")
    run(["cmake", "--build", EXAMPLES, "-j2"])
    # The Python module from the prefix, and the library it loads agrees on the protocol.
    r = run(["/usr/bin/python3", "-c",
             "import fsi_coupling as f; print(f.__file__, f.protocol_version(), "
             "f.library_version())"], env={"PYTHONPATH": PYPATH})
    if not r.stdout.split()[0].startswith(PREFIX) or r.stdout.split()[1] != str(
            protocol_version()):
        fail("fsi_coupling imported from elsewhere or speaks another protocol: " + r.stdout)
    print(r.stdout, end="")


def fsi(*args, env=None, timeout=300, check=True):
    return run([os.path.join(PREFIX, "bin", "fsi"), *args], env=env, timeout=timeout,
               check=check)


def examples():
    """The spring-damper against the closed form of a damped oscillator released from rest at
    the spring's rest length under gravity (zero fluid force)."""
    case = os.path.join(SOURCE, "examples/spring_damper.toml")
    m, k, c, g = 2.0, 800.0, 8.0, 9.8
    w0 = math.sqrt(k / m)
    zeta = c / (2 * math.sqrt(k * m))
    wd = w0 * math.sqrt(1 - zeta ** 2)
    zeq = -m * g / k
    exes = ["spring_damper_cpp", "spring_damper_c"]
    if os.path.exists(os.path.join(EXAMPLES, "spring_damper_f90")):  # built where gfortran is
        exes.append("spring_damper_f90")
    for exe in exes:
        out = os.path.join(WORK, "run-" + exe)
        fsi("run", case, "--out", out, env={
            "FSI_FLUID_EXE": os.path.join(PREFIX, "bin", "fsi_fluid_peer"),
            "FSI_FLUID_ARGS": "--force zero",
            "FSI_STRUCTURE_EXE": os.path.join(EXAMPLES, exe)})
        rows = [list(map(float, l.split(","))) for l in
                open(os.path.join(out, "structure", "timeseries.csv")).read().split("\n")[1:] if l]
        err = 0.0
        for t, z, _, _ in rows:
            exact = zeq * (1 - math.exp(-zeta * w0 * t) * (
                math.cos(wd * t) + zeta * w0 / wd * math.sin(wd * t)))
            err = max(err, abs(z - exact))
        print(f"{exe}: {len(rows) - 1} exchanges to t = {rows[-1][0]:.6g} s, z = {rows[-1][1]:.6g} m"
              f" (closed form {zeq:.6g} m at rest), largest error {err:.3g} m "
              f"= {100 * err / abs(zeq):.3f} % of m g / k")
        if abs(rows[-1][0] - 0.5) > 1e-12:
            fail(f"{exe} ended at t = {rows[-1][0]}, not end_time 0.5")
        if err > 0.01 * abs(zeq):
            fail(f"{exe} departs from the damped oscillator by {err} m")


def conformance(which):
    """`fsi conformance` on the examples named (comma-separated), all at once: each run is
    mostly waiting for the timeouts its cases provoke, so side by side they take the time of the
    longest."""
    peers = {
        "cpp": (os.path.join(EXAMPLES, "spring_damper_cpp"), "examples/spring_damper.toml", []),
        "c": (os.path.join(EXAMPLES, "spring_damper_c"), "examples/spring_damper.toml", []),
        "fortran": (os.path.join(EXAMPLES, "spring_damper_f90"), "examples/spring_damper.toml", []),
        "python": ("/usr/bin/python3 " + os.path.join(SOURCE, "examples/heave_body.py"),
                   "cases/floating_block/floating_block.toml",
                   ["--set", "coarsen=2", "--set", "end_time=0.08"]),
        # The C example under the implicit scheme (protocol version 4): it declares that it can
        # repeat a window and answers a repeat bit for bit as the window's first pass.
        "c_implicit": (os.path.join(EXAMPLES, "spring_damper_c"), "examples/spring_damper.toml",
                       ["--set", "coupling.scheme=implicit", "--only",
                        "normal_run,repeated_window,out_of_order_repeat"]),
    }
    runs = []
    for name in which.split(","):
        if name == "fortran" and not os.path.exists(peers[name][0]):
            print("spring_damper_f90 not built (no Fortran compiler): skipped")
            continue
        peer, case, sets = peers[name]
        cmd = [os.path.join(PREFIX, "bin", "fsi"), "conformance", "--jobs", "3", "--peer", peer,
               os.path.join(SOURCE, case), "--out", os.path.join(WORK, "conformance-" + name),
               *sets]
        print("+", " ".join(cmd), flush=True)
        runs.append((peer, subprocess.Popen(
            cmd, env=dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=PYPATH),
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)))
    failed = []
    for peer, p in runs:
        out, _ = p.communicate(timeout=250)
        print(out, end="")
        if p.returncode != 0:
            failed.append(f"fsi conformance --peer {peer}: exit {p.returncode}")
    if failed:
        fail("; ".join(failed))


def floating():
    """heave_body.py and structure_rigid in the same coarse, short floating-block scene, side by
    side: the fluid measures each one's draft (summary.json draft_m over the last 30 %)."""
    case = os.path.join(SOURCE, "cases/floating_block/floating_block.toml")
    # Coarse and short: 20 mm particles, the tank narrowed from 1.0 m to 0.6 m about the block
    # (0.2 m of free surface on each side, twice output.surface_margin), 0.4 s: the gravity ramp
    # (0.2 s) and the first sinking. 1,600 particles, about 10 s of fluid CPU per run.
    narrow = ["fluid.region[0].min=[0.2, 0.0, 0.0]", "fluid.region[0].max=[0.8, 0.1, 0.16]",
              "fluid.region[1].min=[0.2, 0.0, 0.16]", "fluid.region[2].max=[0.8, 0.1, 0.24]",
              "fluid.wall[0].min=[0.2, 0.0, 0.0]", "fluid.wall[0].max=[0.8, 0.1, 0.45]"]
    sets = []
    for kv in ["coarsen=2", "end_time=0.4", "output.frame_interval=0.4", *narrow]:
        sets += ["--set", kv]
    procs = {}
    for name, env in [("rigid", {}), ("python", {
            "FSI_STRUCTURE_EXE": os.path.join(SOURCE, "examples/heave_body.py"),
            "PYTHONPATH": PYPATH})]:
        out = os.path.join(WORK, "floating-" + name)
        e = dict(os.environ, OMP_NUM_THREADS="1", **env)
        log = open(out + ".log", "w")
        procs[name] = (out, log, subprocess.Popen(
            [os.path.join(PREFIX, "bin", "fsi"), "run", case, "--out", out, *sets], env=e,
            stdout=log, stderr=subprocess.STDOUT))
    drafts = {}
    for name, (out, log, p) in procs.items():
        code = p.wait(timeout=280)
        log.close()
        if code != 0:
            print(open(out + ".log").read())
            fail(f"floating block with {name}: exit {code}")
        s = json.load(open(os.path.join(out, "fluid", "summary.json")))
        drafts[name] = s["draft_m"]
        print(f"{name}: draft {s['draft_m']:.6f} m (Archimedes {s['draft_expected_m']:.6f} m), "
              f"{s['steps']} fluid steps, fluid CPU {s['cpu_time_s']:.1f} s")
    rel = drafts["python"] / drafts["rigid"] - 1
    print(f"heave_body.py floats at {100 * rel:+.4f} % of structure_rigid's draft")
    if abs(rel) > 0.01:
        fail("heave_body.py's draft differs from structure_rigid's by more than 1 %")
    # The motion itself: the heave at the end of the run (structure_rigid's z minus its start).
    rows = {n: [l.split(",") for l in open(os.path.join(WORK, f"floating-{n}", "structure",
                                                            "timeseries.csv")).read().split()[1:]]
            for n in procs}
    rigid = float(rows["rigid"][-1][3]) - float(rows["rigid"][0][3])
    python = float(rows["python"][-1][1])
    print(f"heave at the end: structure_rigid {rigid:.6f} m, heave_body.py {python:.6f} m")
    if abs(python - rigid) > 0.01 * drafts["rigid"]:
        fail("heave_body.py's heave differs from structure_rigid's by more than 1 % of the draft")


if STEP == "install":
    install()
elif STEP == "examples":
    examples()
elif STEP.startswith("conformance-"):
    conformance(STEP.split("-", 1)[1])
elif STEP == "conformance":
    conformance("cpp,c,fortran,python,c_implicit")
elif STEP == "floating":
    floating()
else:
    fail(f"unknown step {STEP}")
print("PASS")
