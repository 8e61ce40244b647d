/* dcone against LAMMPS (the code the paper's authors used), through the
 * files of `dcone export-lammps` (src/lammps/lammps_export.c):
 *
 *  1. Eq. 1 itself.  For strongly deformed configurations of a small sheet
 *     (random affine stretch, large bending, per-particle noise up to 0.25
 *     q0), dc_lammps_write_data writes the sheet at those positions; LAMMPS
 *     evaluates bond_style harmonic K = dcone's bonds.k and angle_style
 *     cosine K = dcone's trip.k (run 0, no pair style, no ring) and dumps
 *     its forces with %.17g: once with both terms, once with bonds only,
 *     once with angles only.  Energies must agree with dc_stretch_compute and
 *     dc_bend_compute to 1e-9 relative and forces to 1e-9 of the largest
 *     force of the term (both sides sum the same few terms in double
 *     precision, in different orders: the differences are a few ulps,
 *     ~1e-15, so 1e-9 leaves room only for a wrong constant or topology).
 *     One configuration is also run on 2 MPI ranks (bonds across ranks need
 *     the ghost cutoff the deck sets) when mpirun is there.
 *  2. The exported deck runs: the damped protocol for a few hundred steps
 *     and the fire protocol for two load steps on a small experiment, with
 *     the Hertz and with the Hooke contact law, clamped, and with the Hertz
 *     law pinned (support = pin: the deck's group of type-2 atoms is the
 *     pinned circle), and indented (support = indent, no atom held: a
 *     point indenter, fix indent plane on the centre particle, and a sphere
 *     of radius 2 mm, fix indent sphere, both moved by the deck's load
 *     variable d; the damped protocol of the point too).  At the last load
 *     step the table's E_stretch, E_bend, E_contact (dcone's torus,
 *     evaluated in LAMMPS by fix addforce), E_indenter (fix indent's
 *     energy) and F (minus the z force on the support's atoms; for indent
 *     minus fix indent's z force on the indenter) must equal dcone's terms
 *     and its support's force evaluated on the snapshot LAMMPS wrote, to
 *     1e-9 relative (both evaluate the same closed-form laws at the same
 *     positions, read back exactly: rounding, ~1e-15, in different
 *     summation orders), the snapshot's types must be the support's, and
 *     the ring (and the indenter) must be touched.
 *
 * Skipped (cmocka skip) only when lmp is not on the PATH.  About 9 lmp
 * processes; their start-up (seconds on a loaded machine) is most of the
 * time. */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "dcone/experiment.h"
#include "terms/forces.h"
#include "io/atomic.h"
#include "io/dump.h"
#include "lammps/lammps.h"
#include "dcone/params.h"
#include "protocol/protocol.h"
#include "support/support.h"
#include "terms/term.h"

#include "testutil.h"

static const double TOL = 1e-9;

/* ---- helpers -------------------------------------------------------------- */

static int on_path(const char *prog)
{
	const char *path = getenv("PATH");
	char buf[1024];

	if (!path)
		return 0;
	while (*path) {
		size_t l = strcspn(path, ":");
		snprintf(buf, sizeof buf, "%.*s/%s", (int)l, path, prog);
		if (l > 0 && access(buf, X_OK) == 0)
			return 1;
		path += l + (path[l] == ':');
	}
	return 0;
}

enum { PATHLEN = 1024 };  /* every buffer that join() fills */

static char *join(char *buf, const char *dir, const char *name)
{
	snprintf(buf, PATHLEN, "%.500s/%.500s", dir, name);
	return buf;
}

static void print_file(const char *path, long max_bytes)
{
	FILE *f = fopen(path, "r");
	char line[512];
	long n = 0;
	if (!f)
		return;
	while (fgets(line, sizeof line, f) && n < max_bytes) {
		print_error("%s", line);
		n += (long)strlen(line);
	}
	fclose(f);
}

/* Runs `launcher lmp -in input -var ...` in dir; fails the test with the
 * end of LAMMPS's output unless it exits with 0. */
static void run_lmp(const char *dir, const char *launcher, const char *input,
                    const char *vars)
{
	char cmd[2048], out[PATHLEN];
	snprintf(cmd, sizeof cmd, "cd '%s' && %s lmp -in '%s' -log log.lammps -screen none "
	         "%s > lmp.out 2>&1", dir, launcher, input, vars);
	int st = system(cmd);
	if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
		print_error("---- %s/log.lammps:\n", dir);
		print_file(join(out, dir, "log.lammps"), 1L << 20);
		print_error("---- %s/lmp.out:\n", dir);
		print_file(join(out, dir, "lmp.out"), 1L << 14);
		fail_msg("lmp failed (status %d): %s", st, cmd);
	}
}

/* The mpirun command line that starts 2 ranks of lmp here ("--allow-run-as-
 * root" for Open MPI under root, as in containers), or NULL if none works. */
static const char *mpi_launcher(void)
{
	static const char *const cand[] = {
		"mpirun --oversubscribe -np 2",
		"mpirun --oversubscribe --allow-run-as-root -np 2",
		"mpirun -np 2",
	};
	char cmd[512];
	if (!on_path("mpirun"))
		return NULL;
	for (size_t i = 0; i < sizeof cand / sizeof cand[0]; i++) {
		/* fails at once where it cannot start (e.g. Open MPI under root) */
		snprintf(cmd, sizeof cmd, "%s true > /dev/null 2>&1 < /dev/null", cand[i]);
		int st = system(cmd);
		if (st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 0)
			return cand[i];
	}
	return NULL;
}

/* The number of MPI ranks LAMMPS reported in dir/log.lammps ("Px by Py by Pz
 * MPI processor grid"), 0 if none. */
static int log_ranks(const char *dir)
{
	char path[PATHLEN], line[512];
	int px, py, pz, ranks = 0;
	FILE *f = fopen(join(path, dir, "log.lammps"), "r");
	if (!f)
		return 0;
	while (fgets(line, sizeof line, f))
		if (strstr(line, "MPI processor grid") &&
		    sscanf(line, " %d by %d by %d", &px, &py, &pz) == 3)
			ranks = px * py * pz;
	fclose(f);
	return ranks;
}

static void rm_rf(const char *dir)
{
	char cmd[1024];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		print_error("could not remove %s\n", dir);
}

static int setup_dir(void **state)
{
	char tmpl[512];
	snprintf(tmpl, sizeof tmpl, "%s/dcone-lmp-XXXXXX",
	         getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
	char *d = mkdtemp(tmpl);
	if (!d)
		return -1;
	*state = strdup(d);
	return *state ? 0 : -1;
}

static int teardown_dir(void **state)
{
	rm_rf(*state);
	free(*state);
	return 0;
}

/* Reads the one frame of a dump; the atoms must be 1..n with the types of
 * support sup (2 where it holds them). */
static void read_frame(const char *path, const struct dc_support *sup,
                       struct dc_dump_frame *fr)
{
	const struct dc_sheet *s = sup->sheet;
	struct dc_dump_frame *frames;
	int nframes;
	char err[DC_ERRLEN] = "";
	if (dc_dump_read(path, &frames, &nframes, err) != DC_OK)
		fail_msg("reading %s: %s", path, err);
	assert_int_equal(nframes, 1);
	*fr = frames[0];
	free(frames);
	assert_int_equal(fr->n, s->n);
	assert_non_null(fr->type);
	for (int i = 0; i < s->n; i++) {
		assert_int_equal(fr->id[i], i + 1);
		assert_int_equal(fr->type[i], sup->fixed[i] ? 2 : 1);
	}
}

/* Column name of frame fr, or fail. */
static const double *column(const struct dc_dump_frame *fr, const char *name)
{
	for (int c = 0; c < fr->ncol; c++)
		if (strcmp(fr->name[c], name) == 0)
			return fr->v + (size_t)c * (size_t)fr->n;
	fail_msg("the dump has no column %s", name);
	return NULL;
}

static double rel(double a, double b)
{
	double s = fmax(fabs(a), fabs(b));
	return s > 0 ? fabs(a - b) / s : 0.0;
}

/* max_i |f_lmp - f_dc| / max_i |f_dc| over all components. */
static double force_diff(const struct dc_dump_frame *fr, const double *f, int n)
{
	const double *fx = column(fr, "fx"), *fy = column(fr, "fy"), *fz = column(fr, "fz");
	double dmax = 0, fmax_ = 0;
	for (int i = 0; i < n; i++) {
		const double l[3] = { fx[i], fy[i], fz[i] };
		double dd = 0, ff = 0;
		for (int a = 0; a < 3; a++) {
			dd += (l[a] - f[3 * i + a]) * (l[a] - f[3 * i + a]);
			ff += f[3 * i + a] * f[3 * i + a];
		}
		dmax = fmax(dmax, sqrt(dd));
		fmax_ = fmax(fmax_, sqrt(ff));
	}
	assert_true(fmax_ > 0);
	return dmax / fmax_;
}

/* ---- 1. Eq. 1 term by term ----------------------------------------------- */

/* One section of the deck per configuration c (data_c.dcone), each with
 * both terms, bonds only and angles only; energies printed and forces
 * dumped with %.17g.  One lmp process for all: its start-up dominates. */
static void crosscheck_deck(const char *path, const struct dc_sheet *s, int nconf)
{
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	for (int c = 0; c < nconf; c++) {
		fprintf(f,
		        "%s"
		        "units           lj\n"
		        "atom_style      angle\n"
		        "boundary        f f f\n"
		        "read_data       data_%d.dcone\n"
		        "bond_style      harmonic\n"
		        "bond_coeff      1 %.17g %.17g\n"
		        "angle_style     cosine\n"
		        "angle_coeff     1 %.17g\n"
		        "comm_modify     cutoff %.17g\n"
		        "thermo_style    custom step ebond eangle\n"
		        "thermo_modify   norm no format float %%.17g\n"
		        "run             0\n"
		        "print           \"$(ebond:%%.17g) $(eangle:%%.17g)\" file e_%d.txt screen no\n"
		        "write_dump      all custom f_full_%d.dump id type x y z fx fy fz modify "
		        "sort id format float %%.17g\n"
		        "angle_coeff     1 0.0\n"
		        "run             0\n"
		        "write_dump      all custom f_bond_%d.dump id type x y z fx fy fz modify "
		        "sort id format float %%.17g\n"
		        "bond_coeff      1 0.0 %.17g\n"
		        "angle_coeff     1 %.17g\n"
		        "run             0\n"
		        "write_dump      all custom f_angle_%d.dump id type x y z fx fy fz modify "
		        "sort id format float %%.17g\n",
		        c > 0 ? "clear\n" : "", c, s->bonds.k, s->bonds.q0, s->trip.k,
		        4.0 * s->bonds.q0, c, c, c, s->bonds.q0, s->trip.k, c);
	}
	assert_false(ferror(f));
	assert_int_equal(fclose(f), 0);
}

struct term_diffs {
	double e_stretch, e_bend;          /* relative energy differences */
	double f_full, f_bond, f_angle;    /* relative force differences */
	double x;                          /* largest |x_lmp - x| [mm] */
};

static void worst_of(struct term_diffs *w, const struct term_diffs *d)
{
	w->e_stretch = fmax(w->e_stretch, d->e_stretch);
	w->e_bend = fmax(w->e_bend, d->e_bend);
	w->f_full = fmax(w->f_full, d->f_full);
	w->f_bond = fmax(w->f_bond, d->f_bond);
	w->f_angle = fmax(w->f_angle, d->f_angle);
	w->x = fmax(w->x, d->x);
}

/* Compares LAMMPS's output for configuration c with dcone's terms at x. */
static void compare_one(const char *dir, int c, const struct dc_support *sup, const double *x,
                        const char *how, struct term_diffs *td)
{
	const struct dc_sheet *s = sup->sheet;
	const int n = s->n;
	char path[PATHLEN], name[64];
	double *fb = calloc(3 * (size_t)n, sizeof *fb);
	double *fa = calloc(3 * (size_t)n, sizeof *fa);
	double *ft = calloc(3 * (size_t)n, sizeof *ft);
	assert_non_null(fb);
	assert_non_null(fa);
	assert_non_null(ft);

	const double Es = dc_stretch_compute(&s->bonds, x, fb);
	const double Eb = dc_bend_compute(&s->trip, x, fa);
	for (int k = 0; k < 3 * n; k++)
		ft[k] = fb[k] + fa[k];

	double el[2];
	snprintf(name, sizeof name, "e_%d.txt", c);
	FILE *f = fopen(join(path, dir, name), "r");
	if (!f)
		fail_msg("LAMMPS did not write %s", path);
	assert_int_equal(fscanf(f, "%lf %lf", &el[0], &el[1]), 2);
	fclose(f);
	td->e_stretch = rel(el[0], Es);
	td->e_bend = rel(el[1], Eb);

	static const char *const kind[3] = { "full", "bond", "angle" };
	const double *ref[3] = { ft, fb, fa };
	double *out[3] = { &td->f_full, &td->f_bond, &td->f_angle };
	td->x = 0;
	for (int k = 0; k < 3; k++) {
		struct dc_dump_frame fr;
		snprintf(name, sizeof name, "f_%s_%d.dump", kind[k], c);
		read_frame(join(path, dir, name), sup, &fr);
		for (int m = 0; m < 3 * n; m++)
			td->x = fmax(td->x, fabs(fr.x[m] - x[m]));
		*out[k] = force_diff(&fr, ref[k], n);
		dc_dump_frame_free(&fr);
	}
	print_message("  %-11s E_s %.6g mJ (rel diff %.2e), E_b %.6g mJ (%.2e); forces: "
	              "both %.2e, bonds %.2e, angles %.2e; positions %.1e mm\n",
	              how, Es, td->e_stretch, Eb, td->e_bend, td->f_full, td->f_bond,
	              td->f_angle, td->x);
	free(fb);
	free(fa);
	free(ft);
}

enum { NCONF = 4 };

static void test_eq1_terms_match_lammps(void **state)
{
	const char *dir = *state;
	if (!on_path("lmp")) {
		print_message("lmp (LAMMPS) is not on the PATH: skipping the LAMMPS cross-check\n");
		skip();
	}
	/* R_p = 9 q0: 301 particles; E and h of the default case */
	struct dc_sheet s;
	struct dc_support sup;
	char err[DC_ERRLEN] = "";
	tu_sheet_build(&s, 9.0, 1.0, 2.0, 3600.0, 0.075);
	if (dc_support_init(&sup, "clamp", &s, (const double[2]){ 0, 0 }, NULL, err) != DC_OK)
		fail_msg("%s", err);
	const int n = s.n;
	double *x = malloc(NCONF * 3 * (size_t)n * sizeof *x);
	assert_non_null(x);
	print_message("sheet: %d particles, %d bonds, %d triplets, %d clamped\n", n, s.bonds.n,
	              s.trip.n, s.n_clamped);

	/* noise amplitudes [q0] on top of the affine stretch and bending */
	static const double amps[NCONF] = { 0.0, 0.05, 0.2, 0.25 };
	struct tu_rng rng;
	char path[PATHLEN], name[64];
	tu_rng_seed(&rng, 20240611);
	for (int c = 0; c < NCONF; c++) {
		double *xc = x + (size_t)c * 3 * (size_t)n, box[6];
		tu_random_deform(s.x0, n, amps[c] * s.bonds.q0, &rng, xc);
		dc_dump_bounds(n, xc, 2.0 * s.bonds.q0, box);
		snprintf(name, sizeof name, "data_%d.dcone", c);
		if (dc_lammps_write_data(join(path, dir, name), &sup, xc, 1.0, box, err) != DC_OK)
			fail_msg("%s", err);
	}
	crosscheck_deck(join(path, dir, "in.check"), &s, NCONF);

	struct term_diffs worst = { 0 };
	run_lmp(dir, "", "in.check", "");
	for (int c = 0; c < NCONF; c++) {
		struct term_diffs td;
		print_message("configuration %d (noise %.2f q0):\n", c, amps[c]);
		compare_one(dir, c, &sup, x + (size_t)c * 3 * (size_t)n, "serial", &td);
		worst_of(&worst, &td);
	}
	/* again on 2 MPI ranks: bonds and angles across ranks need the ghosts */
	const char *mpi = mpi_launcher();
	if (mpi) {
		run_lmp(dir, mpi, "in.check", "");
		assert_int_equal(log_ranks(dir), 2);
		for (int c = 0; c < NCONF; c++) {
			struct term_diffs td;
			compare_one(dir, c, &sup, x + (size_t)c * 3 * (size_t)n, "2 MPI ranks", &td);
			worst_of(&worst, &td);
		}
	} else {
		print_message("no working mpirun: the 2-rank check was left out\n");
	}
	print_message("largest relative differences: E_stretch %.2e, E_bend %.2e, forces "
	              "%.2e (bonds %.2e, angles %.2e); positions read back within %.1e mm\n",
	              worst.e_stretch, worst.e_bend, worst.f_full, worst.f_bond, worst.f_angle,
	              worst.x);
	/* the data file's positions come back exactly (%.17g both ways) */
	assert_true(worst.x == 0.0);
	if (worst.e_stretch > TOL || worst.e_bend > TOL || worst.f_full > TOL ||
	    worst.f_bond > TOL || worst.f_angle > TOL)
		fail_msg("dcone and LAMMPS differ by more than %g (relative)", TOL);
	free(x);
	dc_support_free(&sup);
	dc_sheet_free(&s);
}

/* ---- 2. the exported deck ------------------------------------------------- */

/* The last data row of a table (whitespace-separated numbers, '#' lines
 * skipped) into v[0..ncol). */
static int last_row(const char *path, double *v, int ncol)
{
	FILE *f = fopen(path, "r");
	char line[2048];
	int rows = 0;
	if (!f)
		fail_msg("%s was not written", path);
	while (fgets(line, sizeof line, f)) {
		if (line[0] == '#' || line[0] == '\n')
			continue;
		char *p = line, *end;
		for (int c = 0; c < ncol; c++, p = end) {
			v[c] = strtod(p, &end);
			if (end == p)
				fail_msg("%s: row %d has fewer than %d numbers: %s", path, rows + 1, ncol,
				         line);
		}
		rows++;
	}
	fclose(f);
	return rows;
}

/* Exports the small experiment with contact law `law` (and Hooke's ramp,
 * 0: none) and support `support` (for indent: R_c = 0 and an indenter of
 * radius R_ind, 0: the point) into dir. */
static struct dc_experiment *export_small(const char *dir, int law, double ramp, int support,
                                          double R_ind, int ring_model, struct dc_params *p)
{
	char err[DC_ERRLEN] = "";
	dc_params_defaults(p);
	p->R_p = 8;
	p->R_r = 5;
	p->R_c = 2;
	p->h = 0.1;            /* q0 = 1: 241 particles */
	p->eps_max = 0.2;
	p->steps = 2;
	p->dump_every = 1;
	p->ftol = 1e-7;
	p->fire_max_iter = 1500;
	p->contact_law = law;
	p->contact_k = 0;      /* auto, for the law */
	p->contact_ramp = ramp;
	p->support = support;
	p->ring_model = ring_model;
	if (support == DC_SUPPORT_INDENT) {
		p->R_c = 0;
		p->indenter_radius = R_ind;
	}
	if (dc_params_resolve(p, NULL, err) != DC_OK)
		fail_msg("%s", err);
	struct dc_experiment *ex;
	if (dc_experiment_create(&ex, p, err) != DC_OK)
		fail_msg("%s", err);
	struct dc_lammps_opts lo;
	dc_lammps_opts_defaults(&lo);
	lo.pull_speed = 1.0;
	if (dc_lammps_export(dir, dc_experiment_setup(ex), &lo, err) != DC_OK)
		fail_msg("%s", err);
	return ex;
}

/* The last row of fire.txt against dcone's terms on LAMMPS's last snapshot. */
static void check_fire(const char *dir, const struct dc_experiment *ex, const char *law)
{
	const struct dc_params *p = dc_experiment_params(ex);
	const struct dc_sheet *s = dc_experiment_sheet(ex);
	const struct dc_support *sup = &dc_experiment_setup(ex)->support;
	const struct dc_ring *ring = dc_experiment_ring(ex);
	char path[PATHLEN], snap[PATHLEN];
	/* fire.txt: step d eps F, the terms' energies (DC_TERMS order, the
	 * first three stretch, bend, contact), n_contact residual iterations */
	enum { NC = 4 + DC_NTERMS, NCOL = NC + 3 };
	double row[NCOL];

	assert_int_equal(last_row(join(path, dir, "fire.txt"), row, NCOL), p->steps + 1);
	struct dc_dump_frame fr;
	snprintf(snap, sizeof snap, "%.500s/snapshots/step_%06d.dump", dir, p->steps);
	read_frame(snap, sup, &fr);
	const int n = s->n;
	double *f = calloc(3 * (size_t)n, sizeof *f);
	assert_non_null(f);
	const double Es = dc_stretch_compute(&s->bonds, fr.x, f);
	const double Eb = dc_bend_compute(&s->trip, fr.x, f);
	int nc;
	double pen;
	/* the ring's term (the torus, or its particles: ring_model) */
	double Ec = 0.0;
	{
		const struct dc_term_src src = { s, ring, p, NULL, 0.0 };
		struct dc_term t[DC_NTERMS];
		const int nt = dc_terms_bind(&src, t);
		struct dc_term_contact tc = { 0, 0.0 };
		for (int k = 0; k < nt; k++)
			if (t[k].slot == DC_TERM_contact)
				Ec = t[k].ops->range(t[k].data, 0, n, fr.x, f, &tc);
		nc = tc.n_contact;
		pen = tc.max_pen;
	}
	double F = 0, d = 0;
	for (int i = 0; i < n; i++)
		if (sup->fixed[i]) {
			F -= f[3 * i + 2];
			d += fr.x[3 * i + 2];
		}
	if (sup->n_fixed > 0)
		d /= sup->n_fixed;
	else
		d = row[1];   /* the indenter's travel: the deck's load, checked below */
	/* the indenter (support = indent): its term at the travel d, its force
	 * the support's (dE/dd), against fix indent's energy and z force */
	int slot = -1;
	for (int k = 0; k < DC_NTERMS; k++)
		if (dc_term_registry[k] == &dc_term_indenter)
			slot = k;
	assert_true(slot >= 0);
	double Ei = 0;
	int ni = 0;
	if (sup->n_fixed == 0) {
		const struct dc_term_src src = { s, ring, p, NULL, d };
		struct dc_term t[DC_NTERMS];
		const int nt = dc_terms_bind(&src, t);
		for (int k = 0; k < nt; k++)
			if (t[k].ops == &dc_term_indenter) {
				struct dc_term_contact tc = { 0, 0.0 };
				Ei = t[k].ops->energy(t[k].data, n, fr.x, &tc);
				ni = tc.n_contact;
			}
		F = dc_support_force(sup, d, fr.x, f);
		print_message("  indenter (radius %g mm): %d particles in contact, E_i %.9g mJ "
		              "(LAMMPS %.9g), relative difference %.2e\n", p->indenter_radius, ni,
		              Ei, row[4 + slot], rel(Ei, row[4 + slot]));
		assert_true(ni > 0 && Ei > 0);
	}
	assert_true(rel(Ei, row[4 + slot]) < TOL);
	print_message("fire (%s contact), step %d: d %.6g mm (LAMMPS %.6g), F %.9g N "
	              "(LAMMPS %.9g), E_s %.9g, E_b %.9g, E_c %.9g mJ (LAMMPS %.9g %.9g %.9g), "
	              "contacts %d (LAMMPS %g), residual %.3g N after %g iterations\n",
	              law, p->steps, d, row[1], F, row[3], Es, Eb, Ec, row[4], row[5], row[6],
	              nc, row[NC], row[NC + 1], row[NC + 2]);
	print_message("  largest penetration %.3g mm, ramp %.3g mm\n", pen, ring->ramp);
	print_message("  relative differences: d %.2e, F %.2e, E_s %.2e, E_b %.2e, E_c %.2e\n",
	              rel(d, row[1]), rel(F, row[3]), rel(Es, row[4]), rel(Eb, row[5]),
	              rel(Ec, row[6]));
	assert_true(nc > 0);
	assert_true(pen > ring->ramp);
	assert_int_equal(nc, (int)row[NC]);
	assert_true(rel(d, row[1]) < TOL && fabs(d - dc_experiment_d(p, p->steps)) < 1e-12);
	assert_true(rel(F, row[3]) < TOL);
	assert_true(rel(Es, row[4]) < TOL);
	assert_true(rel(Eb, row[5]) < TOL);
	/* The ring's particles: nm/cut evaluates each pair's (k/2)(reach - r)^2
	 * as E0 ((r/r0)^2 - 2 r/r0) minus its shift -E0, E0 = k reach^2/2: terms
	 * of size 2 E0 that cancel to the pair's energy, each of its ~8
	 * operations rounded to DBL_EPSILON/2 of 2 E0, so LAMMPS's sum is within
	 * 8 DBL_EPSILON E0 per pair of the exact one (5e-9 relative here, where
	 * E_c is 2e-7 E0 a pair): the bound where it exceeds TOL. */
	double ec_round = 0.0;
	if (p->ring_model == DC_RING_PARTICLES) {
		const int m = dc_ring_particles_count(ring, p->ring_spacing);
		long pairs = 0;
		for (int i = 0; i < n; i++)
			for (int j = 0; j < m; j++) {
				double c[3];
				dc_ring_particle_pos(ring, m, j, c);
				const double dx = fr.x[3 * i] - c[0], dy = fr.x[3 * i + 1] - c[1],
				             dz = fr.x[3 * i + 2] - c[2];
				pairs += sqrt(dx * dx + dy * dy + dz * dz) < ring->reach;
			}
		const double E0 = 0.5 * ring->k * ring->reach * ring->reach;
		ec_round = 8.0 * DBL_EPSILON * E0 * (double)pairs;
		print_message("  the ring's %d particles: %ld pairs in contact, |E_c - LAMMPS| "
		              "%.3g mJ against the round-off bound %.3g mJ\n", m, pairs,
		              fabs(Ec - row[6]), ec_round);
		assert_true(pairs > 0);
	}
	assert_true(rel(Ec, row[6]) < TOL || fabs(Ec - row[6]) <= ec_round);
	free(f);
	dc_dump_frame_free(&fr);
}

static void test_exported_deck_runs(void **state)
{
	const char *dir = *state;
	if (!on_path("lmp")) {
		print_message("lmp (LAMMPS) is not on the PATH: skipping the LAMMPS deck run\n");
		skip();
	}
	struct dc_params p;
	char err[DC_ERRLEN] = "", path[PATHLEN], sub[512];
	/* hooke-ramp: a ramp of 3e-5 mm, below the largest penetration at the
	 * last step (asserted in check_fire), so both of its pieces are used;
	 * hertz-pin: the Hertz law with support = pin; indent-point and
	 * indent-sphere: support = indent (no atom held), the point indenter
	 * and a sphere of radius 2 mm (fix indent) */
	/* hooke-particles: the ring as particles (ring_model = particles, pair_style
	 * nm/cut in the deck), damped and fire */
	enum { NCASE = 7 };
	static const int laws[NCASE] = { DC_CONTACT_HERTZ, DC_CONTACT_HOOKE, DC_CONTACT_HOOKE,
	                                 DC_CONTACT_HERTZ, DC_CONTACT_HERTZ, DC_CONTACT_HERTZ,
	                                 DC_CONTACT_HOOKE };
	static const double ramps[NCASE] = { 0.0, 0.0, 3e-5, 0.0, 0.0, 0.0, 0.0 };
	static const int supports[NCASE] = { DC_SUPPORT_CLAMP, DC_SUPPORT_CLAMP, DC_SUPPORT_CLAMP,
	                                     DC_SUPPORT_PIN, DC_SUPPORT_INDENT, DC_SUPPORT_INDENT,
	                                     DC_SUPPORT_CLAMP };
	static const double R_ind[NCASE] = { 0, 0, 0, 0, 0.0, 2.0, 0 };
	static const int models[NCASE] = { DC_RING_TORUS, DC_RING_TORUS, DC_RING_TORUS,
	                                   DC_RING_TORUS, DC_RING_TORUS, DC_RING_TORUS,
	                                   DC_RING_PARTICLES };
	static const char *const law_name[NCASE] = { "hertz", "hooke", "hooke-ramp", "hertz-pin",
	                                             "indent-point", "indent-sphere",
	                                             "hooke-particles" };

	for (int l = 0; l < NCASE; l++) {
		snprintf(sub, sizeof sub, "%.400s/%.16s", dir, law_name[l]);
		if (dc_io_mkdir(sub, err) != DC_OK)
			fail_msg("%s", err);
		struct dc_experiment *ex = export_small(sub, laws[l], ramps[l], supports[l], R_ind[l],
		                                        models[l], &p);
		if (l == 0 || l == 4 || l == 6) {
			/* damped: a few hundred MD steps; the table and the dump */
			run_lmp(sub, "", "in.dcone", "-var md_steps 400 -var md_per_step 100");
			/* damped.txt: md_step time d eps F, the terms' energies,
			 * n_contact residual ke */
			double row[8 + DC_NTERMS];
			assert_int_equal(last_row(join(path, sub, "damped.txt"), row, 8 + DC_NTERMS), 5);
			assert_true(row[0] == 400);
			assert_true(row[2] > 0 && isfinite(row[4]));   /* d > 0, F finite */
			/* the indenter's travel is the load variable: pull_speed time */
			if (supports[l] == DC_SUPPORT_INDENT)
				assert_true(rel(row[2], row[1] * 1.0) < TOL);
			struct dc_dump_frame *frames;
			int nframes;
			if (dc_dump_read(join(path, sub, "damped.dump"), &frames, &nframes, err) != DC_OK)
				fail_msg("%s", err);
			assert_true(nframes >= 1);
			assert_int_equal(frames[0].n, dc_experiment_sheet(ex)->n);
			dc_dump_frames_free(frames, nframes);
		}
		/* fire: two load steps */
		run_lmp(sub, "", "in.dcone", "-var protocol fire");
		check_fire(sub, ex, law_name[l]);
		dc_experiment_destroy(ex);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_eq1_terms_match_lammps, setup_dir,
		                                teardown_dir),
		cmocka_unit_test_setup_teardown(test_exported_deck_runs, setup_dir, teardown_dir),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
