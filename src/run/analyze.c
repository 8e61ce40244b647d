/* dcone analyze's library part (analyze.h): the snapshots of a run, or
 * dumps matched to the lattice, through the observers into a directory. */
#include <dirent.h>
#include <glob.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/atomic.h"
#include "io/column.h"
#include "io/dump.h"
#include "io/input.h"
#include "io/steps_csv.h"
#include "run/obs_out.h"
#include "dcone/provenance.h"
#include "protocol/protocol.h"
#include "run/analyze.h"
#include "setup/setup.h"

struct analysis {
	const struct dc_analyze_opts *o;
	struct dc_setup su;
	struct dc_model model;       /* su's, on one thread */
	struct dc_obs_out obs;
	int obs_ready;
	int nsnap;
	int *snap;               /* steps */
	double *frames;          /* dump mode: nsnap * 3n positions in sheet order */
	double z_ref;            /* dump mode: the support's load in the reference [mm] */
};

static int cmp_int(const void *a, const void *b)
{
	int x = *(const int *)a, y = *(const int *)b;
	return (x > y) - (x < y);
}

/* DIR/snapshots/step_*.dump, sorted by step. */
static int list_snapshots(struct analysis *A, const char *dir, char *err)
{
	char path[4200];
	snprintf(path, sizeof path, "%s/snapshots", dir);
	DIR *d = opendir(path);
	if (!d)
		return dc_io_errno(err, "cannot read directory", path);
	struct dirent *e;
	int cap = 64;
	A->snap = malloc((size_t)cap * sizeof *A->snap);
	while (A->snap && (e = readdir(d))) {
		int step;
		char tail[8];
		if (sscanf(e->d_name, "step_%d.dum%1[p]%c", &step, tail, tail + 1) != 2)
			continue;
		if (A->nsnap == cap) {
			cap *= 2;
			int *t = realloc(A->snap, (size_t)cap * sizeof *t);
			if (!t)
				break;
			A->snap = t;
		}
		A->snap[A->nsnap++] = step;
	}
	closedir(d);
	if (!A->snap) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	if (A->nsnap == 0) {
		snprintf(err, DC_ERRLEN, "%.300s has no step_NNNNNN.dump snapshots", path);
		return DC_EINVAL;
	}
	qsort(A->snap, (size_t)A->nsnap, sizeof *A->snap, cmp_int);
	return DC_OK;
}

static int positions(void *ctx, int step, double *x, char *err)
{
	struct analysis *A = ctx;
	const int n = A->su.sheet.n;
	for (int k = 0; k < A->nsnap; k++) {
		if (A->snap[k] != step)
			continue;
		if (A->frames) {
			memcpy(x, A->frames + (size_t)k * 3 * (size_t)n, 3 * (size_t)n * sizeof *x);
			return DC_OK;
		}
		return dc_snapshot_read(A->o->dir, step, n, dc_dump_coord_max(A->su.p.R_p), x, err);
	}
	snprintf(err, DC_ERRLEN, "no positions for step %d", step);
	return DC_EINVAL;
}

/* ---- reference positions from a LAMMPS data file ---------------------------- */

/* The Atoms section: "id mol type x y z" (atom_style angle, bond,
 * molecular: the default), "id type x y z" (# atomic), "id mol type q x y z"
 * (# full); image flags after z are ignored.  ref[3 (id - 1) ...] for ids
 * 1..n. */
static int read_data_atoms(const char *path, int n, double *ref, char *err)
{
	FILE *f;
	int rc = dc_io_open_input(path, &f, NULL, err);
	if (rc != DC_OK)
		return rc;
	char line[1024];
	int in = 0, got = 0, xcol = 3;
	long ln = 0;
	while (rc == DC_OK && fgets(line, sizeof line, f)) {
		ln++;
		char *hash = strchr(line, '#');
		if (!in) {
			if (strncmp(line, "Atoms", 5) == 0) {
				in = 1;
				if (hash && strstr(hash, "atomic"))
					xcol = 2;
				else if (hash && strstr(hash, "full"))
					xcol = 4;
			}
			continue;
		}
		if (hash)
			*hash = '\0';
		double v[10];
		int nv = 0;
		char *p = line, *end;
		while (nv < 10) {
			double t = strtod(p, &end);
			if (end == p)
				break;
			v[nv++] = t;
			p = end;
		}
		if (nv == 0) {
			if (got > 0 && strspn(line, " \t\r\n") != strlen(line))
				break;    /* the next section */
			if (got > 0 && got >= n)
				break;
			continue;
		}
		if (nv < xcol + 3) {
			snprintf(err, DC_ERRLEN, "%.300s line %ld: an Atoms line needs %d numbers", path,
			         ln, xcol + 3);
			rc = DC_EIO;
			break;
		}
		int id = (int)v[0];
		if (id < 1 || id > n) {
			snprintf(err, DC_ERRLEN, "%.300s line %ld: atom id %d is not in 1..%d", path, ln,
			         id, n);
			rc = DC_EIO;
			break;
		}
		memcpy(ref + 3 * (size_t)(id - 1), v + xcol, 3 * sizeof *v);
		got++;
	}
	fclose(f);
	if (rc == DC_OK && got != n) {
		snprintf(err, DC_ERRLEN, "%.300s: found %d atoms in its Atoms section, the dumps "
		         "have %d", path, got, n);
		rc = DC_EIO;
	}
	return rc;
}

/* map[a] = sheet particle of dump atom a, from reference positions ref (3n,
 * lab frame): each must sit within q0/4 of a distinct lattice site. */
static int match_sites(const struct analysis *A, const struct dc_observer *ob, int n,
                       const double *ref, int *map, char *err)
{
	const struct dc_sheet *s = &A->su.sheet;
	const struct dc_params *p = &A->su.p;
	const double q0 = s->p.q0, h3 = sqrt(3.0) / 2.0;
	double cx = 0, cy = 0;
	if (A->o->offset_given) {
		double a = p->offset_angle * M_PI / 180.0;
		cx = p->offset * cos(a);
		cy = p->offset * sin(a);
	} else {
		for (int i = 0; i < n; i++) {
			cx += ref[3 * i];
			cy += ref[3 * i + 1];
		}
		cx /= n;
		cy /= n;
	}
	unsigned char *used = calloc((size_t)s->n, 1);
	if (!used) {
		snprintf(err, DC_ERRLEN, "out of memory");
		return DC_ENOMEM;
	}
	const struct dc_lattice_map *m = &ob->map;
	int rc = DC_OK;
	for (int i = 0; i < n && rc == DC_OK; i++) {
		double x = ref[3 * i] - cx, y = ref[3 * i + 1] - cy;
		int ib = (int)lround(y / (h3 * q0));
		int ia = (int)lround(x / q0 - 0.5 * ib);
		int a = ia - m->ia_min, b = ib - m->ib_min;
		int j = a >= 0 && a < m->na && b >= 0 && b < m->nb ? m->id[b * m->na + a] : -1;
		if (j < 0 || used[j] ||
		    hypot(x - s->x0[3 * j], y - s->x0[3 * j + 1]) > 0.25 * q0) {
			snprintf(err, DC_ERRLEN, "atom %d at reference (%.6g, %.6g) mm from the centre "
			         "(%.6g, %.6g) is not %s site of the lattice of R_p = %g, q0 = %g",
			         i + 1, x, y, cx, cy, j >= 0 && used[j] ? "on its own" : "on a",
			         s->p.R_p, q0);
			rc = DC_EINVAL;
			break;
		}
		used[j] = 1;
		map[i] = j;
	}
	free(used);
	return rc;
}

static int cmp_frame(const void *a, const void *b)
{
	const struct dc_dump_frame *x = a, *y = b;
	return (x->timestep > y->timestep) - (x->timestep < y->timestep);
}

/* Reads every frame of the dumps into A->frames (sheet order). */
static int load_dumps(struct analysis *A, const char *pattern, const char *data, char *err)
{
	glob_t g;
	struct dc_dump_frame *all = NULL;
	int nall = 0, rc = DC_OK;
	if (glob(pattern, 0, NULL, &g) != 0 || g.gl_pathc == 0) {
		snprintf(err, DC_ERRLEN, "--dump %.300s: no such file", pattern);
		return DC_EINVAL;
	}
	/* every frame is of the sheet: its atoms and its size bound the read */
	const struct dc_dump_limits lim = { A->su.sheet.n, dc_dump_coord_max(A->su.p.R_p), -1 };
	for (size_t k = 0; k < g.gl_pathc && rc == DC_OK; k++) {
		struct dc_dump_frame *fr = NULL;
		int nfr = 0;
		rc = dc_dump_read_limited(g.gl_pathv[k], &lim, &fr, &nfr, err);
		if (rc != DC_OK)
			break;
		struct dc_dump_frame *t = realloc(all, (size_t)(nall + nfr) * sizeof *t);
		if (!t) {
			dc_dump_frames_free(fr, nfr);
			rc = DC_ENOMEM;
			snprintf(err, DC_ERRLEN, "out of memory reading the dumps");
			break;
		}
		all = t;
		memcpy(all + nall, fr, (size_t)nfr * sizeof *fr);
		nall += nfr;
		free(fr);
	}
	globfree(&g);
	if (rc == DC_OK && nall == 0) {
		snprintf(err, DC_ERRLEN, "--dump %.300s: no frames", pattern);
		rc = DC_EINVAL;
	}
	const int n = A->su.sheet.n;
	for (int k = 0; rc == DC_OK && k < nall; k++)
		if (all[k].n != n) {
			snprintf(err, DC_ERRLEN, "frame %d (timestep %ld) has %d atoms; the sheet of "
			         "R_p = %g, q0 = %g has %d", k + 1, all[k].timestep, all[k].n,
			         A->su.sheet.p.R_p, A->su.sheet.p.q0, n);
			rc = DC_EINVAL;
		}
	if (rc == DC_OK)
		qsort(all, (size_t)nall, sizeof *all, cmp_frame);
	/* a frame's step is its TIMESTEP: steps.csv, events.csv and summary.json
	 * number the frames by it, so it must be a step number and one frame's */
	for (int k = 0; rc == DC_OK && k < nall; k++)
		if (all[k].timestep < 0 || all[k].timestep > INT_MAX) {
			snprintf(err, DC_ERRLEN, "frame %d has timestep %ld, not a step number "
			         "(0 to %d)", k + 1, all[k].timestep, INT_MAX);
			rc = DC_EINVAL;
		} else if (k > 0 && all[k].timestep == all[k - 1].timestep) {
			snprintf(err, DC_ERRLEN, "two frames have timestep %ld: each frame's "
			         "TIMESTEP must be its own", all[k].timestep);
			rc = DC_EINVAL;
		}
	double *ref = rc == DC_OK ? malloc(3 * (size_t)n * sizeof *ref) : NULL;
	int *map = rc == DC_OK ? malloc((size_t)n * sizeof *map) : NULL;
	if (rc == DC_OK && (!ref || !map)) {
		snprintf(err, DC_ERRLEN, "out of memory");
		rc = DC_ENOMEM;
	}
	if (rc == DC_OK) {
		/* atoms are sorted by id in every frame: atom a of every frame is the same */
		for (int k = 1; k < nall && rc == DC_OK; k++)
			if (memcmp(all[k].id, all[0].id, (size_t)n * sizeof *all[0].id) != 0) {
				snprintf(err, DC_ERRLEN, "frame %d has other atom ids than the first", k + 1);
				rc = DC_EINVAL;
			}
		if (rc == DC_OK && data) {
			double *byid = malloc(3 * (size_t)n * sizeof *byid);
			rc = byid ? read_data_atoms(data, n, byid, err) : DC_ENOMEM;
			for (int a = 0; rc == DC_OK && a < n; a++) {
				if (all[0].id[a] < 1 || all[0].id[a] > n) {
					snprintf(err, DC_ERRLEN, "atom id %d is not in 1..%d", all[0].id[a], n);
					rc = DC_EINVAL;
				} else {
					memcpy(ref + 3 * a, byid + 3 * (all[0].id[a] - 1), 3 * sizeof *ref);
				}
			}
			free(byid);
		} else if (rc == DC_OK) {
			memcpy(ref, all[0].x, 3 * (size_t)n * sizeof *ref);
		}
	}
	if (rc == DC_OK)
		rc = match_sites(A, &A->obs.ob, n, ref, map, err);
	if (rc == DC_OK) {
		A->frames = malloc((size_t)nall * 3 * (size_t)n * sizeof *A->frames);
		A->snap = malloc((size_t)nall * sizeof *A->snap);
		if (!A->frames || !A->snap) {
			snprintf(err, DC_ERRLEN, "out of memory for %d frames", nall);
			rc = DC_ENOMEM;
		}
	}
	for (int k = 0; rc == DC_OK && k < nall; k++) {
		double *x = A->frames + (size_t)k * 3 * (size_t)n;
		for (int a = 0; a < n; a++) {
			/* lab frame: the reference centre goes back onto the run's offset */
			memcpy(x + 3 * map[a], all[k].x + 3 * a, 3 * sizeof *x);
		}
		A->snap[k] = (int)all[k].timestep;
	}
	if (rc == DC_OK) {
		A->nsnap = nall;
		/* the support's reference load: that of the reference positions */
		double *xr = malloc(3 * (size_t)n * sizeof *xr);
		if (!xr) {
			snprintf(err, DC_ERRLEN, "out of memory");
			rc = DC_ENOMEM;
		} else {
			for (int a = 0; a < n; a++)
				memcpy(xr + 3 * map[a], ref + 3 * a, 3 * sizeof *xr);
			A->z_ref = dc_support_load(&A->su.support, xr);
		}
		free(xr);
	}
	free(ref);
	free(map);
	dc_dump_frames_free(all, nall);
	return rc;
}

/* The rows, observables and outputs of every snapshot. */
static int analyse(struct analysis *A, const char *out, char *err)
{
	const struct dc_params *p = &A->su.p;
	const char *pattern = A->o->dump;
	struct dc_step *run_rows = NULL, *rows = NULL;
	int nrun = 0, rc;
	char path[4300];

	if (!pattern) {
		snprintf(path, sizeof path, "%s/steps.csv", A->o->dir);
		if (access(path, F_OK) == 0) {
			rc = dc_steps_csv_read(path, dc_experiment_last_step(p) + 1, &run_rows,
			                       &nrun, NULL, err);
			if (rc != DC_OK)
				return rc;
		}
	}
	const int n = A->su.sheet.n;
	rc = dc_obs_out_init(&A->obs, &A->su, 1, err);
	if (rc != DC_OK)
		goto out;
	A->obs_ready = 1;
	/* the top views' scripts read the run's snapshots; a dump has none */
	A->obs.run_dir = pattern ? "" : A->o->dir;
	if (pattern)
		rc = load_dumps(A, pattern, A->o->data, err);
	else
		rc = list_snapshots(A, A->o->dir, err);
	if (rc != DC_OK)
		goto out;
	dc_obs_series_free(&A->obs.ser);
	rc = dc_obs_series_init(&A->obs.ser, A->nsnap, err);
	rows = calloc((size_t)A->nsnap, sizeof *rows);
	double *x = malloc(3 * (size_t)n * sizeof *x), *f = malloc(3 * (size_t)n * sizeof *f);
	if (rc == DC_OK && (!rows || !x || !f)) {
		snprintf(err, DC_ERRLEN, "out of memory");
		rc = DC_ENOMEM;
	}
	if (rc == DC_OK)
		rc = dc_io_mkdir(out, err);
	for (int k = 0; rc == DC_OK && k < A->nsnap; k++) {
		int step = A->snap[k];
		rc = positions(A, step, x, err);
		if (rc != DC_OK)
			break;
		struct dc_step *row = &rows[k];
		const struct dc_step *rr = NULL;
		for (int j = 0; j < nrun; j++)
			if (run_rows[j].step == step)
				rr = &run_rows[j];
		if (rr) {
			*row = *rr;
		} else {
			memset(row, 0, sizeof *row);
			row->step = step;
			row->force = row->residual = row->seconds = NAN;
			row->stable = -1;
			row->converged = 1;
			if (pattern) {
				row->d = dc_support_load(&A->su.support, x) - A->z_ref;
				row->eps = dc_schedule_eps(p, row->d);
			} else {
				row->d = dc_experiment_d(p, step);
				row->eps = p->eps_max * step / p->steps;
			}
			/* the energies (a dump has none), and the support's force */
			struct dc_energy e;
			A->model.load = pattern ? row->d + A->z_ref : row->d;
			dc_model_eval(&A->model, x, f, &e);
			dc_step_energies(row, &e);
			if (pattern)
				row->force = dc_support_force(&A->su.support, row->d + A->z_ref, x, f);
		}
		rc = dc_obs_out_step(&A->obs, step, row->eps, row->force, x, err);
		if (rc == DC_OK)
			rc = dc_obs_out_write_profiles(&A->obs, out, step, x, err);
	}
	free(x);
	free(f);
	if (rc == DC_OK) {
		struct dc_column extra[DC_OBS_NCOL];
		dc_obs_out_columns(&A->obs, extra);
		snprintf(path, sizeof path, "%s/steps.csv", out);
		rc = dc_steps_csv_write(path, rows, A->nsnap, extra, DC_OBS_NCOL, err);
	}
	if (rc == DC_OK) {
		/* the build that computed this analysis */
		struct dc_provenance pv;
		dc_provenance_collect(&pv, p->threads);
		rc = dc_obs_out_write_tables(&A->obs, out, nrun ? run_rows : NULL, nrun, &pv, NULL,
		                             err);
	}
	if (rc == DC_OK)
		rc = dc_obs_out_write_figures(&A->obs, out, rows, A->nsnap, A->snap, A->nsnap,
		                              positions, A, err);
out:
	free(run_rows);
	free(rows);
	return rc;
}

int dc_analyze(const struct dc_params *p, const struct dc_analyze_opts *o, const char *out,
               int *nsnap, char *err)
{
	struct analysis A = { .o = o };
	int rc = dc_setup_build(&A.su, p, err);
	if (rc != DC_OK)
		return rc;
	/* one thread, no per-thread arrays: the energies as the terms sum them */
	A.model = (struct dc_model){ .sheet = &A.su.sheet, .ring = &A.su.ring,
	                             .params = &A.su.p, .fixed = A.su.support.fixed,
	                             .nthreads = 1 };
	rc = dc_model_terms_init(&A.model, err);
	if (rc != DC_OK) {
		dc_setup_free(&A.su);
		return rc;
	}
	rc = analyse(&A, out, err);
	dc_model_terms_free(&A.model);
	*nsnap = A.nsnap;
	if (A.obs_ready)
		dc_obs_out_free(&A.obs);
	dc_setup_free(&A.su);
	free(A.snap);
	free(A.frames);
	return rc;
}
