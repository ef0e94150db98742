/* fsi_coupling.h: the C API of the coupling library, the structure's side of the protocol
 * (interface/PROTOCOL.md) for solvers in C, Fortran (iso_c_binding), Python (ctypes) or any
 * language with a C foreign-function interface.
 *
 * Plain C89 declarations: an opaque handle, fixed-width integers, doubles, NUL-terminated UTF-8
 * strings. Nothing of C++ crosses this ABI (no exception escapes a function: every failure is a
 * return code, with its one-line message from fsi_last_error()). libfsi_coupling.so's SOVERSION
 * is FSI_COUPLING_ABI_VERSION.
 *
 *   fsi_structure* s;
 *   if (fsi_structure_open(argc, argv, "my_solver", 0.0, &s) != FSI_OK) die(fsi_last_error());
 *   fsi_structure_handshake(s, node_count, cells, cell_count);     once: the interface layout
 *   for (;;) {
 *     int rc = fsi_structure_exchange(s, x, v, f, &dt);            x^n, v^n out; F, dt in
 *     if (rc == FSI_FINISHED) break;                               the fluid ended the run
 *     if (rc != FSI_OK) die(fsi_last_error());
 *     advance(dt, f);                                              exactly dt
 *   }
 *   fsi_structure_goodbye(s);
 *   fsi_structure_close(s);
 *
 * Heartbeats need nothing from the caller: a thread inside the library sends them while the
 * solver computes and watches the fluid's; a silent, crashed or refusing fluid comes back as
 * FSI_ERROR_RUN from the call that waits for it. Every array is 3N doubles, node-major
 * (x0 y0 z0 x1 ...), SI units. Functions taking a handle are not thread-safe on the same handle.
 */
#ifndef FSI_COUPLING_H
#define FSI_COUPLING_H

#include <stddef.h>
#include <stdint.h>

/* FSI_COUPLING_ABI_VERSION, FSI_COUPLING_PROTOCOL_VERSION, FSI_COUPLING_LIBRARY_VERSION,
 * generated from the build (the protocol version from protocol.hpp, its one definition). */
#include "fsi_coupling_version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes. Negative: an error; the message is fsi_last_error(). A program that stops on one
 * exits with -code (the project's convention: 2 bad input, 1 a run-time failure). */
enum fsi_status {
  FSI_OK = 0,
  FSI_FINISHED = 1,      /* fsi_structure_exchange: the fluid said goodbye; call goodbye() */
  FSI_ERROR_RUN = -1,    /* run-time failure: refused handshake, peer died or silent, NaN, ... */
  FSI_ERROR_INPUT = -2,  /* bad input: command line, case file, key, layout, argument */
  FSI_ERROR_MISSING = -3 /* fsi_case_*: the key is absent and no fallback was given */
};

typedef struct fsi_structure fsi_structure; /* one coupled structure (opaque) */

/* The protocol version the library speaks, and the library's version "MAJOR.MINOR.PATCH". */
int fsi_protocol_version(void);
const char* fsi_library_version(void);

/* The message of the last failed call of this thread (one line, UTF-8); "" if none. Valid until
 * the thread's next call into the library. */
const char* fsi_last_error(void);

/* Opens the structure's side from the command line every solver of a scene gets from `fsi run`:
 *   PROGRAM CASE.toml [--out DIR] [--set key=value ...] [--endpoint URL]
 * (argv[0] is the program; any other option is refused: a program with options of its own takes
 * them out of argv first; --help is refused too, the program prints its own help). Reads the case
 * file with its overrides (the fluid reads the same, and the handshake compares their hashes), its
 * [coupling] section and end_time, creates the output folder DIR (default out/<case name>) and
 * writes DIR/case.resolved.toml. `solver` names this program in messages; `own_dt` is its nominal
 * step, s (0: not limited; NaN or negative: FSI_ERROR_INPUT). Does not connect yet. On success *out
 * is a handle for fsi_structure_close(); on failure *out is NULL. */
int fsi_structure_open(int argc, char* const* argv, const char* solver, double own_dt,
                       fsi_structure** out);

/* Case values (dotted keys, arrays of tables indexed: "structure.shape[0].center"), as the case
 * file and its overrides give them. `fallback` NULL: the key is required (FSI_ERROR_MISSING when
 * absent); otherwise *fallback is returned for an absent key. A key of the wrong type is
 * FSI_ERROR_INPUT naming its file and line. */
int fsi_case_has(const fsi_structure* s, const char* key); /* 1 or 0 */
int fsi_case_double(const fsi_structure* s, const char* key, const double* fallback, double* value);
/* Exactly n reals ("[1.0, 2.0, 3.0]"). */
int fsi_case_vector(const fsi_structure* s, const char* key, size_t n, const double* fallback,
                    double* values);
/* Copies the string (NUL-terminated) into buf of `size` bytes; FSI_ERROR_INPUT if it does not
 * fit. `fallback` NULL: required. */
int fsi_case_string(const fsi_structure* s, const char* key, const char* fallback, char* buf,
                    size_t size);

/* The output folder (--out) and the case's end_time, s. */
const char* fsi_structure_out_dir(const fsi_structure* s);
double fsi_structure_end_time(const fsi_structure* s);

/* The case's top-level dimension: 3, or 2 for a plane scene in the x-z plane (z up; positions,
 * velocities and forces keep 3 components with y = 0, forces per metre of depth). It sets the
 * cells of the layout below. */
int fsi_structure_dimension(const fsi_structure* s);

/* Connects to the fluid and declares the interface layout: node_count nodes and cell_count
 * hexahedra of 8 node indices each, 8 * cell_count in all (VTK_HEXAHEDRON order,
 * docs/CONVENTIONS.md); in a plane scene (fsi_structure_dimension() == 2) quadrilaterals of 4,
 * 4 * cell_count in all (VTK_QUAD order in the x-z plane, PROTOCOL.md). Checks the fluid's answer
 * (protocol version, dimension, units, case hash, exchange_every, end_time, the layout it
 * received). A bad layout is FSI_ERROR_INPUT; a refusal or a timeout FSI_ERROR_RUN. So is (as
 * FSI_ERROR_INPUT) a count above 100,000,000 (a negative count converted to unsigned), and a
 * --set override of a key that no fsi_case_* call has read, outside the sections of the fluid
 * and the launcher ([fluid], [output], [coupling], [limits], the top-level keys): a mistyped
 * --set structure.stifness=... is named, with the key read that it most resembles. */
int fsi_structure_handshake(fsi_structure* s, uint32_t node_count, const uint32_t* cells,
                            uint32_t cell_count);
/* Before the handshake, for a run restarted from the solver's own checkpoint: the handshake
 * declares exchange `step` at `time` as the start (the fluid must restart from the same
 * exchange; another is refused as bad input) and the clock continues from there. */
int fsi_structure_resume(fsi_structure* s, uint64_t step, double time);
/* Before the handshake: declares (can = 1) that this solver can repeat a window, which
 * [coupling] scheme = "implicit" needs (PROTOCOL.md "Implicit windows"): after each
 * receive_forces it asks fsi_structure_window_repeated(); 1: go back to the state it held when
 * this window's first forces arrived, then advance with the new forces; 0: a new window, keep
 * the current state (the one just sent, now final). */
int fsi_structure_set_can_repeat(fsi_structure* s, int can);
/* 1 when the forces just received redo the window just advanced (see above); else 0. */
int fsi_structure_window_repeated(const fsi_structure* s);
/* The fluid's program name, after the handshake. */
const char* fsi_structure_peer(const fsi_structure* s);

/* One exchange: sends positions x and velocities v (3N each) at step n and time T^n, then waits
 * for the fluid's forces of the window [T^n, T^n + dt]: writes f (3N, N, time-averaged over the
 * window) and *dt. The caller then advances its structure by exactly *dt; step and time have
 * already moved on to n + 1 and T^n + dt. FSI_FINISHED when the fluid ended the run instead (after
 * the state at end_time); f and *dt are then untouched. A non-finite value in x or v is refused
 * before sending (FSI_ERROR_RUN naming the node; the fluid is told why). */
int fsi_structure_exchange(fsi_structure* s, const double* x, const double* v, double* f,
                           double* dt);
/* The two halves of fsi_structure_exchange, for a solver that computes between them. */
int fsi_structure_send_state(fsi_structure* s, const double* x, const double* v);
int fsi_structure_receive_forces(fsi_structure* s, double* f, double* dt);

/* 1 when the forces just received asked for a checkpoint: the solver saves what it needs to
 * restart at the current step (before its next send_state), PROTOCOL.md; else 0. */
int fsi_structure_checkpoint_requested(const fsi_structure* s);

/* The coupling step index n and time T^n, s (bit for bit the fluid's). */
uint64_t fsi_structure_step(const fsi_structure* s);
double fsi_structure_time(const fsi_structure* s);

/* Ends the run normally: sends goodbye and waits (up to coupling.peer_timeout) for the fluid's. */
int fsi_structure_goodbye(fsi_structure* s);
/* Tells the fluid this side stops on an error (best effort; never fails). */
void fsi_structure_fail(fsi_structure* s, const char* why);
/* Frees the handle (NULL is fine). Without a goodbye or fail before, the fluid is told that this
 * side stopped before the end of the run. */
void fsi_structure_close(fsi_structure* s);

#ifdef __cplusplus
}
#endif

#endif /* FSI_COUPLING_H */
