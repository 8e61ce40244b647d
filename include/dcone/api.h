/* The binding API: a small, stable set of functions over opaque handles,
 * strings and flat arrays, for programs that cannot include the C structs
 * of the other headers (Python's ctypes in python/dcone, any other FFI).
 * Its layout never depends on a struct's fields: adding a parameter, a
 * steps.csv column or a field of struct dc_step changes none of these
 * signatures.
 *
 * Conventions (as the rest of libdcone):
 *   - every function that can fail returns an enum dc_status and fills err,
 *     a buffer of DC_ERRLEN bytes the caller owns, with a one-line message
 *     that names the value and where it came from;
 *   - a handle is created by one function and freed by its _free/_destroy
 *     (NULL is fine there); the caller owns it;
 *   - a pointer returned by an accessor is owned by the handle and valid
 *     until the handle's next step or its destruction; an array the caller
 *     passes in (double *out) has the length stated and is filled;
 *   - units: mm, MPa, N, mJ, rad; positions and forces are flat double[3n]
 *     arrays (x0 y0 z0 x1 ...), particle indices 0-based.
 *
 * Typical use (the Python package does exactly this):
 *	dc_case_new(&c, err);  dc_case_set(c, "h", "0.1", "Python", err);
 *	dc_case_resolve(c, err);
 *	dc_case_run(c, "runs/a", DC_RUNDIR_NEW, "my script", &status, err);   or
 *	dc_driver_create(&d, c, err);
 *	while (!dc_driver_done(d)) { dc_driver_step(d, err); dc_driver_value(d, "force", &F); }
 *	dc_driver_destroy(d);  dc_case_free(c);
 */
#ifndef DCONE_API_H
#define DCONE_API_H

#include <stddef.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"

/* ---- a case: parameters and where each came from ------------------------- */

struct dc_case;

/* A case holding the defaults (DC_ENOMEM if it cannot be allocated). */
int dc_case_new(struct dc_case **c, char *err);
void dc_case_free(struct dc_case *c);
/* key = value as text (dc_params_set: a number, "auto", an enum's name);
 * where names the source for messages ("Python", "plan.ini line 3"). */
int dc_case_set(struct dc_case *c, const char *key, const char *value,
                const char *where, char *err);
/* The keys of an INI case file on top (dc_params_load_ini). */
int dc_case_load_ini(struct dc_case *c, const char *path, char *err);
/* Derives the auto values and checks every rule (dc_params_resolve);
 * dc_driver_create and dc_case_run need a resolved case. */
int dc_case_resolve(struct dc_case *c, char *err);
/* The value of key as dc_params_format_value writes it (round-trip exact);
 * DC_EINVAL for an unknown key or a buf too short (64 bytes suffice). */
int dc_case_get(const struct dc_case *c, const char *key, char *buf, size_t len,
                char *err);
/* The parameters (owned by c). */
const struct dc_params *dc_case_params(const struct dc_case *c);

/* The run directory of `dcone run` for c (resolved): dc_rundir_open, run
 * and close, as the program does, with mode an enum dc_rundir_mode
 * (0 new, 1 force, 2 resume: c must then hold the parameters of DIR's
 * case.ini, dc_rundir_load_params) and command the line that log.txt
 * records after "dcone VERSION: " (NULL: none).  stop (NULL: never): the
 * run stops after the step in which *stop became nonzero (set it from
 * another thread).  log.txt ends with "done: exit status S", and *status
 * gets S as the program's exit status would be: 0 every step converged,
 * 1 a step did not converge or the run failed, 2 bad input (DIR not empty,
 * in use, its checkpoint), 130 stopped.  Returns DC_OK when the run ended
 * (every step converged, or on_fail = continue: *status says), DC_EINTR
 * when stopped, DC_ENOCONV when a step did not converge and on_fail =
 * stop, else the error (err names it in each case but DC_OK). */
int dc_case_run(const struct dc_case *c, const char *dir, int mode, const char *command,
                const int *stop, int *status, char *err);

/* ---- a driver: the experiment, step by step ------------------------------ */

struct dc_driver;

/* The experiment of the resolved case c (copied: c may be freed), with
 * nothing computed yet: the next step is 0, the flat sheet. */
int dc_driver_create(struct dc_driver **d, const struct dc_case *c, char *err);
void dc_driver_destroy(struct dc_driver *d);

/* Computes the next load step (dc_experiment_next) and its observables
 * (dc_observe: n_w, A_w, n_cones, n_narrow, theta_c, the cones), exactly
 * as a run does.  DC_OK also for a step that did not converge (its
 * "converged" value is 0); DC_EINVAL after the last step. */
int dc_driver_step(struct dc_driver *d, char *err);
/* Computes an equilibrium at the clamp height `height` [mm] of the
 * caller's choosing (dc_experiment_step_to: ε = height / (R_r − R_c),
 * quasi-statically, in increments of at most the run's load step, each
 * with the snap check and the stability certificate of a load step) as
 * the next step, and its observables: a
 * protocol scripted by the caller (unloading, cycles, finer steps).  After
 * step 0, protocol = quasistatic, |height| <= R_p; it may go past the
 * run's last step (dc_driver_done then says 1, dc_driver_step refuses,
 * this goes on).  DC_OK also for a step that did not converge. */
int dc_driver_step_to(struct dc_driver *d, double height, char *err);
/* The step last computed (-1 before the first), the last step of the
 * run, and 1 when every step is done. */
int dc_driver_step_index(const struct dc_driver *d);
int dc_driver_last_step(const struct dc_driver *d);
int dc_driver_done(const struct dc_driver *d);

/* The last step's value of a steps.csv column by name ("eps", "force",
 * "E_bend", "converged", "n_w", "theta_c", ... every column of
 * docs/output.md, ints as doubles).  DC_EINVAL before the first step or
 * for an unknown name. */
int dc_driver_value(const struct dc_driver *d, const char *name, double *v, char *err);
/* The column names in steps.csv's order: i from 0 while non-NULL. */
const char *dc_driver_column(int i);
/* Its unit ("mm", "N", ...; "" for a pure number), NULL past the end. */
const char *dc_driver_column_unit(int i);

/* The sheet: particles, reference positions (3n, z = 0, sheet centre at
 * the origin) and the support's flags (n, 1 for a particle it holds: the
 * clamped disk, the pinned circle; the name is the clamp's, the first
 * support's). */
int dc_driver_n(const struct dc_driver *d);
const double *dc_driver_reference(const struct dc_driver *d);
const unsigned char *dc_driver_clamped(const struct dc_driver *d);
/* Bonds (2 nb indices) and bending triplets (3 nt, the middle one second),
 * in the lattice's order; *count gets nb or nt. */
const int *dc_driver_bonds(const struct dc_driver *d, int *count);
const int *dc_driver_triplets(const struct dc_driver *d, int *count);
/* The reference lattice's triangles: *count gets nt, the return 3 nt
 * particle indices, each triangle counter-clockwise seen from +z
 * (malloc'd once, owned by d). */
const int *dc_driver_triangles(struct dc_driver *d, int *count, char *err);

/* Positions (3n) [mm] of the last step (the flat sheet before the first). */
const double *dc_driver_positions(const struct dc_driver *d);
/* f = -dE/dx [N] (3n, every particle, the support's too: minus the sum of
 * their f_z is the reaction) at the current positions, and energies[dc_driver_energy_count()
 * + 1] [mJ] = each energy term's (today stretching, bending, ring contact),
 * then the total (energies may be NULL). */
int dc_driver_forces(struct dc_driver *d, double *f, double *energies, char *err);
/* The number of energy terms, and term k's name ("stretch", "bend",
 * "contact", ...; NULL out of range): dc_driver_forces's energies, E_NAME
 * in steps.csv. */
int dc_driver_energy_count(void);
const char *dc_driver_energy_name(int k);
/* The last step's lifted arcs (cones.csv's rows): *count gets their
 * number (at most DC_OBS_CONE_CAP stored), the return 6 doubles each:
 * centre, half_angle, lo, hi [rad], lift [mm], major (1 or 0). */
const double *dc_driver_cones(const struct dc_driver *d, int *count);

#endif /* DCONE_API_H */
