#!/usr/bin/python3
"""The Python module fsi_coupling (issue 20) from the build tree, without a fluid: errors as
exceptions carrying the library's one line (InputError / RunError with exit codes 2 / 1), case
values, arrays checked before they reach the library, a bad layout refused before connecting,
no fluid found after connect_timeout. The exchange itself runs against real fluids in the
conformance tests (test_package_conformance) and the floating block (test_package_floating).

    test_python_module.py BUILD_DIR
"""
import os
import shutil
import subprocess
import sys

import numpy as np

BUILD = os.path.abspath(sys.argv[1])
sys.path.insert(0, os.path.join(BUILD, "python"))
import fsi_coupling as fc  # noqa: E402

WORK = os.path.join(BUILD, "test_out", "python_module")
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
CASE = os.path.join(WORK, "case.toml")
with open(CASE, "w") as f:
    f.write('end_time = 0.5\n[structure]\nsolver = "mine"\nmass = 2.0\ncenter = [1.0, 2.0, 3.0]\n'
            '[coupling]\nheartbeat_interval = 0.1\npeer_timeout = 0.5\nconnect_timeout = 0.5\n')
ARGS = ["test", CASE, "--out", os.path.join(WORK, "out"), "--endpoint",
        "ipc://" + os.path.join(WORK, "nobody.ipc")]
failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def raises(kind, fn, text):
    try:
        fn()
    except kind as e:
        check(text in str(e), f"{kind.__name__} naming '{text}': {e}")
        return e
    except Exception as e:  # noqa: BLE001
        check(False, f"expected {kind.__name__}, got {type(e).__name__}: {e}")
        return None
    check(False, f"expected {kind.__name__} naming '{text}', nothing raised")
    return None


check(fc.protocol_version() >= 1, f"protocol version {fc.protocol_version()}")
e = raises(fc.InputError, lambda: fc.Structure(["test", os.path.join(WORK, "none.toml")]),
           "none.toml")
check(e is not None and e.exit_code == 2, "bad input exits 2")

s = fc.Structure(ARGS + ["--set", "structure.mass=3.0"], "test_python_module")
check(s.case_double("structure.mass") == 3.0, "case_double sees the --set override")
check(s.case_double("structure.damping", 4.0) == 4.0, "case_double falls back")
check(list(s.case_vector("structure.center", 3)) == [1.0, 2.0, 3.0], "case_vector")
check(s.case_string("structure.solver") == "mine", "case_string")
check(s.has("structure.center") and not s.has("structure.stiffness"), "has")
check(s.end_time == 0.5 and s.out_dir.endswith("out"), "end_time, out_dir")
raises(fc.InputError, lambda: s.case_double("structure.stiffness"), "structure.stiffness")
raises(fc.InputError, lambda: s.case_double("structure.solver"), "structure.solver")
raises(fc.InputError, lambda: s.exchange(np.zeros(24), np.zeros(24), np.zeros(24)),
       "before handshake")
raises(fc.InputError, lambda: s.handshake(8, np.array([[0, 1, 2, 3, 4, 5, 6, 8]])), "8")
raises(fc.InputError, lambda: s.handshake(8, [0, 1, 2]), "8 per cell")
e = raises(fc.RunError, lambda: s.handshake(8, np.arange(8)), "connect_timeout")
check(e is not None and e.exit_code == 1, "a run-time failure exits 1")
check(s.dimension == 3, "dimension 3 by default")
s.close()
s.close()  # twice is fine

# Issue 34: a case path as a string is one path, not its characters; a negative node count is
# refused here (ctypes would wrap it to 4294967295); a NaN or negative own_dt and a --set that
# nobody read are refused by the library.
here = os.getcwd()
os.chdir(WORK)  # its output folder is out/case, relative to where it runs
q = fc.Structure(CASE, "test_python_module")
os.chdir(here)
check(q.case_double("structure.mass") == 2.0 and q.out_dir.endswith("case"),
      "Structure('case.toml') opens the case (out/<case name>)")
raises(fc.InputError, lambda: q.handshake(-1, np.arange(8)), "node_count = -1: must be a count >= 0")
raises(fc.InputError, lambda: q.handshake(8, -np.arange(8)), "cells: expected node indices >= 0")
q.close()
raises(TypeError, lambda: fc.Structure(["test", CASE, "--out", 3]), "argv[3]: expected a string")
raises(TypeError, lambda: fc.Structure(42), "argv: expected a list of strings")
for bad in (float("nan"), -1.0):
    raises(fc.InputError, lambda: fc.Structure(ARGS, "t", own_dt=bad),
           "the structure's nominal step must be a finite number of seconds >= 0")
u = fc.Structure(ARGS + ["--set", "structure.stifness=3"], "test_python_module")
raises(fc.InputError, lambda: u.handshake(8, np.arange(8)),
       "--set structure.stifness=3: unknown key 'structure.stifness': nothing read it")
u.close()

# A plane scene (dimension = 2, PROTOCOL.md version 3): quadrilaterals of 4 node indices.
p = fc.Structure(ARGS + ["--set", "dimension=2"], "test_python_module")
check(p.dimension == 2, "dimension 2 from the case")
raises(fc.InputError, lambda: p.handshake(4, [0, 1, 2, 3, 0, 1]), "4 per cell")
raises(fc.RunError, lambda: p.handshake(4, np.array([[0, 1, 2, 3]])), "connect_timeout")
p.close()

# Array checks of the exchange (on an object whose layout is known, without a fluid).
t = fc.Structure(ARGS, "test_python_module")
t._n3 = 24
raises(fc.InputError, lambda: t.exchange(np.zeros(24), np.zeros(24), np.zeros(23)), "23 values")
raises(fc.InputError, lambda: t.exchange(np.zeros(24), np.zeros(24), np.zeros(24, np.float32)),
       "writable C-contiguous float64")
raises(fc.InputError, lambda: t.exchange(np.zeros(24), np.zeros(24), np.zeros(48)[::2]),
       "writable C-contiguous float64")
# An input array that is not float64 is converted (a copy), the library then refuses the call:
# it was never connected.
raises(fc.InputError, lambda: t.exchange(list(range(24)), np.zeros(24), np.zeros(24)),
       "before fsi_structure_handshake")
t.close()

# run_main: "program: error: message" and the exit code.
r = subprocess.run([sys.executable, "-c",
                    "import sys, fsi_coupling as f; f.run_main('prog', lambda: "
                    "f.Structure(['x', '/none.toml']))"],
                   env=dict(os.environ, PYTHONPATH=os.path.join(BUILD, "python")),
                   capture_output=True, text=True)
check(r.returncode == 2 and r.stderr.startswith("prog: error: ") and
      r.stderr.count("\n") == 1, f"run_main: exit {r.returncode}, {r.stderr.strip()}")

print("FAIL" if failures else "PASS")
sys.exit(1 if failures else 0)
