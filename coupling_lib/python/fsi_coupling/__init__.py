"""The structure's side of the fluid-structure coupling protocol (interface/PROTOCOL.md) in Python.

ctypes over the C API (fsi_coupling.h): no compiled extension and no package beyond numpy. The
arrays go to and come from the library without a copy when they are C-contiguous float64 arrays
of 3N values (positions, velocities, forces node-major: x0 y0 z0 x1 ...):

    import sys, numpy as np, fsi_coupling
    with fsi_coupling.Structure(sys.argv, "my_body") as s:     # CASE --out DIR --set ... --endpoint
        s.handshake(node_count, cells)                         # cells: (M, 8) node indices
        f = np.zeros(3 * node_count)
        while (dt := s.exchange(x, v, f)) is not None:         # None: the fluid ended the run
            advance(dt, f)
        s.goodbye()

A refused handshake, a silent or crashed fluid, a NaN force raise RunError; bad input (case file,
key, layout) InputError; both carry the library's one-line message. fsi_coupling.run_main(name,
body) turns them into "name: error: ..." and exit codes 1 / 2, as every solver of the project does.
The library is found through FSI_COUPLING_LIBRARY (a path) or beside this package.
"""

import ctypes as _c
import os as _os
import sys as _sys

import numpy as _np

try:
    from ._library import LIBRARY as _LIBRARY
except ImportError:  # a copy of the sources without the generated file
    _LIBRARY = "libfsi_coupling.so.1"

__all__ = ["Structure", "Error", "InputError", "RunError", "protocol_version",
           "library_version", "run_main"]

OK, FINISHED, ERROR_RUN, ERROR_INPUT, ERROR_MISSING = 0, 1, -1, -2, -3


class Error(Exception):
    """A failure reported by the coupling library; `exit_code` is what the program should return."""
    exit_code = 1


class RunError(Error):
    """A run-time failure: refused handshake, fluid died or silent, non-finite value, timeout."""
    exit_code = 1


class InputError(Error):
    """Bad input: command line, case file, key, value, layout."""
    exit_code = 2


def _load():
    lib = _c.CDLL(_os.environ.get("FSI_COUPLING_LIBRARY") or _LIBRARY)
    P, D, I, U32, U64, S = _c.c_void_p, _c.c_double, _c.c_int, _c.c_uint32, _c.c_uint64, _c.c_char_p
    sig = {
        "fsi_protocol_version": (I, []),
        "fsi_library_version": (S, []),
        "fsi_last_error": (S, []),
        "fsi_structure_open": (I, [I, _c.POINTER(S), S, D, _c.POINTER(P)]),
        "fsi_case_has": (I, [P, S]),
        "fsi_case_double": (I, [P, S, P, P]),
        "fsi_case_vector": (I, [P, S, _c.c_size_t, P, P]),
        "fsi_case_string": (I, [P, S, S, P, _c.c_size_t]),
        "fsi_structure_out_dir": (S, [P]),
        "fsi_structure_end_time": (D, [P]),
        "fsi_structure_dimension": (I, [P]),
        "fsi_structure_handshake": (I, [P, U32, P, U32]),
        "fsi_structure_peer": (S, [P]),
        "fsi_structure_resume": (I, [P, U64, D]),
        "fsi_structure_checkpoint_requested": (I, [P]),
        "fsi_structure_set_can_repeat": (I, [P, I]),
        "fsi_structure_window_repeated": (I, [P]),
        "fsi_structure_exchange": (I, [P, P, P, P, P]),
        "fsi_structure_send_state": (I, [P, P, P]),
        "fsi_structure_receive_forces": (I, [P, P, P]),
        "fsi_structure_step": (U64, [P]),
        "fsi_structure_time": (D, [P]),
        "fsi_structure_goodbye": (I, [P]),
        "fsi_structure_fail": (None, [P, S]),
        "fsi_structure_close": (None, [P]),
    }
    for name, (res, args) in sig.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    return lib


_lib = _load()


def protocol_version():
    """The wire protocol version the library speaks."""
    return _lib.fsi_protocol_version()


def library_version():
    return _lib.fsi_library_version().decode()


def _check(rc):
    if rc >= 0:
        return rc
    msg = _lib.fsi_last_error().decode("utf-8", "replace")
    raise (InputError if rc in (ERROR_INPUT, ERROR_MISSING) else RunError)(msg)


def _array(a, n, name, writable=False):
    """`a` as a C-contiguous float64 array of n values: the same memory when it already is one
    (the zero-copy path), else a converted copy (never for an output array)."""
    if writable:
        if not (isinstance(a, _np.ndarray) and a.dtype == _np.float64 and a.flags.c_contiguous
                and a.flags.writeable):
            raise InputError(f"{name}: needs a writable C-contiguous float64 numpy array")
    else:
        a = _np.ascontiguousarray(a, dtype=_np.float64)
    if a.size != n:
        raise InputError(f"{name}: {a.size} values, the interface needs {n} (3 per node)")
    return a


class Structure:
    """One coupled structure: the handle of fsi_structure_open()."""

    def __init__(self, argv=None, solver="python_structure", own_dt=0.0):
        self._h = None  # until the library hands out a handle (close() and __del__ need it)
        if isinstance(argv, (str, bytes, _os.PathLike)):
            # One case path, not a list: list("case.toml") would be its characters.
            argv = [solver, argv]
        elif argv is None:
            argv = _sys.argv
        try:
            argv = list(argv)
        except TypeError:
            raise TypeError(f"argv: expected a list of strings (CASE --out DIR ...) or one case"
                            f" path, got {type(argv).__name__}") from None
        for k, a in enumerate(argv):
            if not isinstance(a, (str, bytes, _os.PathLike)):
                raise TypeError(f"argv[{k}]: expected a string, got {type(a).__name__} {a!r}")
        arr = (_c.c_char_p * (len(argv) + 1))(*[_os.fsencode(a) for a in argv], None)
        h = _c.c_void_p()
        _check(_lib.fsi_structure_open(len(argv), arr, solver.encode(), float(own_dt),
                                       _c.byref(h)))
        self._h = h
        self._n3 = 0
        self._dt = _c.c_double()
        self._dt_ref = _c.addressof(self._dt)

    # ---- case values (the case file with its --set overrides, as the fluid reads it) ----
    def has(self, key):
        return bool(_lib.fsi_case_has(self._h, key.encode()))

    def case_double(self, key, fallback=None):
        v = _c.c_double()
        fb = _c.byref(_c.c_double(fallback)) if fallback is not None else None
        _check(_lib.fsi_case_double(self._h, key.encode(), fb, _c.byref(v)))
        return v.value

    def case_vector(self, key, n, fallback=None):
        out = _np.empty(n)
        fb = None
        if fallback is not None:
            fb_arr = _array(fallback, n, key)
            fb = fb_arr.ctypes.data
        _check(_lib.fsi_case_vector(self._h, key.encode(), n, fb, out.ctypes.data))
        return out

    def case_string(self, key, fallback=None):
        buf = _c.create_string_buffer(4096)
        fb = fallback.encode() if fallback is not None else None
        _check(_lib.fsi_case_string(self._h, key.encode(), fb, buf, len(buf)))
        return buf.value.decode()

    @property
    def out_dir(self):
        return _lib.fsi_structure_out_dir(self._h).decode()

    @property
    def end_time(self):
        return _lib.fsi_structure_end_time(self._h)

    @property
    def step(self):
        return _lib.fsi_structure_step(self._h)

    @property
    def time(self):
        return _lib.fsi_structure_time(self._h)

    @property
    def peer(self):
        return _lib.fsi_structure_peer(self._h).decode()

    @property
    def checkpoint_requested(self):
        """The forces just received asked for a checkpoint (save before the next state)."""
        return bool(_lib.fsi_structure_checkpoint_requested(self._h))

    def set_can_repeat(self, can=True):
        """Before handshake(): this solver can repeat a window (coupling.scheme = "implicit",
        PROTOCOL.md "Implicit windows"): after each receive_forces, window_repeated() says whether
        to go back to the state held when this window's first forces arrived."""
        _check(_lib.fsi_structure_set_can_repeat(self._h, 1 if can else 0))

    @property
    def window_repeated(self):
        """True when the forces just received redo the window just advanced."""
        return bool(_lib.fsi_structure_window_repeated(self._h))

    def resume(self, step, time):
        """Before handshake(), for a run restarted from the solver's own checkpoint: start at
        exchange `step`, time `time` (the fluid must restart from the same exchange)."""
        _check(_lib.fsi_structure_resume(self._h, int(step), float(time)))

    # ---- the coupling ----
    @property
    def dimension(self):
        """The case's top-level dimension: 3, or 2 for a plane scene in the x-z plane."""
        return _lib.fsi_structure_dimension(self._h)

    def handshake(self, node_count, cells):
        """Connects and declares the layout: cells is (M, 8) (or 8M) node indices, VTK order;
        in a plane scene (dimension 2) (M, 4) quadrilaterals in the x-z plane, VTK_QUAD order."""
        per = 4 if self.dimension == 2 else 8
        # A negative count would wrap to 4294967295 nodes through ctypes' uint32.
        if isinstance(node_count, bool) or not isinstance(node_count, (int, _np.integer)):
            raise InputError(f"node_count: expected an integer, got {type(node_count).__name__}")
        if not 0 <= int(node_count) <= 0xFFFFFFFF:
            raise InputError(f"node_count = {int(node_count)}: must be a count >= 0")
        cells = _np.asarray(cells)
        if cells.size and (not _np.issubdtype(cells.dtype, _np.integer) or cells.min() < 0):
            raise InputError("cells: expected node indices >= 0 (integers)")
        cells = _np.ascontiguousarray(cells, dtype=_np.uint32).reshape(-1)
        if cells.size % per:
            raise InputError(f"cells: {cells.size} node indices, not {per} per cell"
                             f" (dimension {self.dimension})")
        _check(_lib.fsi_structure_handshake(self._h, int(node_count), cells.ctypes.data,
                                            cells.size // per))
        self._n3 = 3 * int(node_count)

    def _connected(self, what):
        if not self._n3:
            raise InputError(f"{what} before handshake()")

    def send_state(self, x, v):
        self._connected("send_state")
        x, v = _array(x, self._n3, "x"), _array(v, self._n3, "v")
        _check(_lib.fsi_structure_send_state(self._h, x.ctypes.data, v.ctypes.data))

    def receive_forces(self, forces=None):
        """(forces, dt) of the current window, or None when the fluid ended the run. `forces`,
        if given (a float64 array of 3N), is filled in place."""
        self._connected("receive_forces")
        f = _np.empty(self._n3) if forces is None else _array(forces, self._n3, "forces", True)
        if _check(_lib.fsi_structure_receive_forces(self._h, f.ctypes.data, self._dt_ref)):
            return None
        return f, self._dt.value

    def exchange(self, x, v, forces):
        """Sends x, v (3N each), fills `forces` (a writable float64 array of 3N) with the
        window's forces and returns its dt; None when the fluid ended the run instead."""
        self._connected("exchange")
        x, v = _array(x, self._n3, "x"), _array(v, self._n3, "v")
        f = _array(forces, self._n3, "forces", True)
        if _check(_lib.fsi_structure_exchange(self._h, x.ctypes.data, v.ctypes.data,
                                              f.ctypes.data, self._dt_ref)):
            return None
        return self._dt.value

    def goodbye(self):
        _check(_lib.fsi_structure_goodbye(self._h))

    def fail(self, why):
        _lib.fsi_structure_fail(self._h, str(why).encode("utf-8", "replace"))

    def close(self):
        if self._h:
            _lib.fsi_structure_close(self._h)
            self._h = None

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        if value is not None:
            self.fail(value)  # the fluid learns why at once, not after a timeout
        self.close()
        return False

    def __del__(self):
        self.close()


def run_main(program, body):
    """Runs body() and exits as the project's solvers do: 0, or "program: error: message" on
    stderr and 2 (bad input) / 1 (anything else)."""
    try:
        code = body()
    except Error as e:
        print(f"{program}: error: {e}", file=_sys.stderr)
        _sys.exit(e.exit_code)
    except Exception as e:  # a bug in the caller's body: still one line and exit 1
        print(f"{program}: error: {type(e).__name__}: {e}", file=_sys.stderr)
        _sys.exit(1)
    _sys.exit(code or 0)
