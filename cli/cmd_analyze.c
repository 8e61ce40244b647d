/* dcone analyze: recomputes every observable of a run from its snapshots,
 * or of LAMMPS dumps written by another program.
 *
 *   dcone analyze DIR [-o OUT]
 *     the reference lattice from DIR/case.ini (dc_params_load_ini +
 *     dc_experiment_create, the very sheet of the run), the positions from
 *     DIR/snapshots/step_*.dump, eps/force/energies/solver record of those
 *     steps from DIR/steps.csv (if present).  Writes OUT/steps.csv (the
 *     snapshot steps), cones.csv, events.csv, summary.json, profiles/,
 *     figures/; OUT defaults to DIR/analysis.
 *
 *   dcone analyze --dump FILE_OR_GLOB [--data FILE] [KEY=VALUE ...] -o OUT
 *     the geometry from KEY=VALUE (the parameters of dcone run); the sheet
 *     is dcone's lattice for them, and every atom is matched to a site by
 *     its reference position: from the first frame (it must be the flat
 *     sheet), or from the Atoms section of a LAMMPS data file.  The
 *     reference centre is the offset (if given) or the first frame's
 *     centroid.  eps = (mean z of the clamped atoms - their reference z) /
 *     (R_r - R_c); energies and the clamp force (-sum of the model's z
 *     forces on the clamped atoms) from the positions.
 *
 * Every output numbers a snapshot by its load step (directory mode: the
 * step of its file name, which is its TIMESTEP) or a frame by its TIMESTEP
 * (--dump): steps.csv's step, events.csv's step and summary.json's w_step,
 * F_c_step and first_cone_step, so that they compare with the run's own. */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <glob.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "terms/forces.h"
#include "io/atomic.h"
#include "io/column.h"
#include "io/dump.h"
#include "io/input.h"
#include "io/outdir.h"
#include "io/steps_csv.h"
#include "dcone/params.h"
#include "dcone/provenance.h"

#include "cli_params.h"
#include "cli_util.h"
#include "commands.h"
#include "run/obs_out.h"
#include "dcone/analysis.h"
#include "dcone/observe.h"
#include "dcone/sheet.h"
#include "model/model.h"

static const char usage[] =
	"usage: dcone analyze DIR [-o OUT] [--force] [cone_touch=VALUE] [cone_angle=ring|sheet]\n"
	"       dcone analyze --dump FILE_OR_GLOB [--data LAMMPS.data] [KEY=VALUE ...] -o OUT\n"
	"                     [--force]\n"
	"\n"
	"Recomputes the observables (n_w, A_w, n_cones, n_narrow, theta_c, the cones,\n"
	"the events, the summary, the profiles and the figures) from the snapshots of\n"
	"the run in DIR, into OUT (default DIR/analysis), or from LAMMPS text dumps of\n"
	"the same kind of sheet written by another program: KEY=VALUE give its\n"
	"parameters as for 'dcone run' (R_p, R_r, R_c, h, q0, ring_lip,\n"
	"contact_radius, offset, ...); atoms are matched to the lattice sites by their\n"
	"reference positions, from the first frame (the flat sheet) or from --data.\n"
	"cone_touch=VALUE [mm] and cone_angle=ring|sheet re-read the cones with another\n"
	"touching threshold or in the flat sheet's angles (docs/parameters.md); the\n"
	"run's other parameters come from DIR/case.ini.\n"
	"Steps are load steps (a dump's TIMESTEP) everywhere: events and the summary's\n"
	"steps are resolved to the snapshot interval only (docs/output.md).\n"
	"\n"
	"  -o, --output OUT      where to write (required with --dump): a new or empty\n"
	"                        directory, or DIR/analysis; never another run's directory\n"
	"      --force           OUT may hold an earlier analysis: the files dcone analyze\n"
	"                        writes are replaced, any others are left alone\n"
	"      --dump PATTERN    LAMMPS text dump(s): a file or a quoted glob; frames in\n"
	"                        timestep order\n"
	"      --data FILE       reference positions from a LAMMPS data file's Atoms\n"
	"  -h, --help            show this help\n"
	"\n"
	"Exit status: 0 done, 1 the analysis failed, 2 a bad command line, parameter or\n"
	"OUT, or DIR is in use by a run.\n";

struct analyze {
	struct dc_params p;
	struct dc_params_prov *prov;
	struct dc_experiment *ex;
	const struct dc_sheet *s;
	struct dc_obs_out obs;
	int obs_ready;
	int nsnap;
	int *snap;               /* steps (directory mode) */
	double *frames;          /* dump mode: nsnap * 3n positions in sheet order */
	const char *dir;
	double z_ref;            /* dump mode: reference height of the clamp [mm] */
};

static int cmp_int(const void *a, const void *b)
{
	int x = *(const int *)a, y = *(const int *)b;
	return (x > y) - (x < y);
}

/* DIR/snapshots/step_*.dump, sorted by step. */
static int list_snapshots(struct analyze *A, const char *dir, char *err)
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
	struct analyze *A = ctx;
	const int n = A->s->n;
	for (int k = 0; k < A->nsnap; k++) {
		if (A->snap[k] != step)
			continue;
		if (A->frames) {
			memcpy(x, A->frames + (size_t)k * 3 * (size_t)n, 3 * (size_t)n * sizeof *x);
			return DC_OK;
		}
		return dc_snapshot_read(A->dir, step, n, dc_dump_coord_max(A->p.R_p), x, err);
	}
	snprintf(err, DC_ERRLEN, "no positions for step %d", step);
	return DC_EINVAL;
}

/* Energies of x (the columns a dump does not have), and the model's forces
 * at x into f. */
static void energies(const struct dc_sheet *s, const struct dc_experiment *ex, const double *x,
                     double *f, struct dc_step *row)
{
	const struct dc_model m = { .sheet = s, .ring = dc_experiment_ring(ex),
	                            .params = dc_experiment_params(ex), .fixed = s->clamped,
	                            .nthreads = 1 };
	struct dc_energy e;
	dc_model_eval(&m, x, f, &e);
	dc_step_set_energies(row, &e);
}

/* The force on the clamp, -sum of the z forces of the model on the clamped
 * particles: what dcone's steps.csv and LAMMPS's table (minus fz of the
 * clamp group) report, in a relaxed state and during damped dynamics. */
static double clamp_force(const struct dc_sheet *s, const double *f)
{
	double F = 0.0;
	for (int i = 0; i < s->n; i++)
		if (s->clamped[i])
			F -= f[3 * i + 2];
	return F;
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
static int match_sites(const struct analyze *A, const struct dc_observer *ob, int n,
                       const double *ref, int *map, char *err)
{
	const struct dc_sheet *s = A->s;
	const double q0 = s->p.q0, h3 = sqrt(3.0) / 2.0;
	double cx = 0, cy = 0;
	if (A->prov->where[dc_params_index("offset")][0]) {
		double a = A->p.offset_angle * M_PI / 180.0;
		cx = A->p.offset * cos(a);
		cy = A->p.offset * sin(a);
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
static int load_dumps(struct analyze *A, const char *pattern, const char *data, char *err)
{
	glob_t g;
	struct dc_dump_frame *all = NULL;
	int nall = 0, rc = DC_OK;
	if (glob(pattern, 0, NULL, &g) != 0 || g.gl_pathc == 0) {
		snprintf(err, DC_ERRLEN, "--dump %.300s: no such file", pattern);
		return DC_EINVAL;
	}
	/* every frame is of the sheet: its atoms and its size bound the read */
	const struct dc_dump_limits lim = { A->s->n, dc_dump_coord_max(A->p.R_p), -1 };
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
	const int n = A->s->n;
	for (int k = 0; rc == DC_OK && k < nall; k++)
		if (all[k].n != n) {
			snprintf(err, DC_ERRLEN, "frame %d (timestep %ld) has %d atoms; the sheet of "
			         "R_p = %g, q0 = %g has %d", k + 1, all[k].timestep, all[k].n,
			         A->s->p.R_p, A->s->p.q0, n);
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
		/* the clamp's reference height: mean z of the clamped atoms in ref */
		double z0 = 0;
		int nc = 0;
		for (int a = 0; a < n; a++)
			if (A->s->clamped[map[a]]) {
				z0 += ref[3 * a + 2];
				nc++;
			}
		A->z_ref = nc ? z0 / nc : 0.0;
	}
	free(ref);
	free(map);
	dc_dump_frames_free(all, nall);
	return rc;
}

/* Mean z of the clamped particles [mm]. */
static double clamp_height(const struct dc_sheet *s, const double *x)
{
	double z = 0;
	int nc = 0;
	for (int i = 0; i < s->n; i++)
		if (s->clamped[i]) {
			z += x[3 * i + 2];
			nc++;
		}
	return nc ? z / nc : 0.0;
}

static int analyze(struct analyze *A, const char *out, const char *pattern,
                   const char *data, char *err)
{
	struct dc_step *run_rows = NULL, *rows = NULL;
	int nrun = 0, rc;
	char path[4300];

	if (!pattern) {
		snprintf(path, sizeof path, "%s/steps.csv", A->dir);
		if (access(path, F_OK) == 0) {
			rc = dc_steps_csv_read(path, dc_experiment_last_step(&A->p) + 1, &run_rows,
			                       &nrun, NULL, err);
			if (rc != DC_OK)
				return rc;
		}
	}
	const int n = A->s->n;
	rc = dc_obs_out_init(&A->obs, A->ex, 1, err);
	if (rc != DC_OK)
		goto out;
	A->obs_ready = 1;
	/* the top views' scripts read the run's snapshots; a dump has none */
	A->obs.run_dir = pattern ? "" : A->dir;
	if (pattern)
		rc = load_dumps(A, pattern, data, err);
	else
		rc = list_snapshots(A, A->dir, err);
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
				row->d = clamp_height(A->s, x) - A->z_ref;
				row->eps = row->d / (A->p.R_r - A->p.R_c);
			} else {
				row->d = dc_experiment_d(&A->p, step);
				row->eps = A->p.eps_max * step / A->p.steps;
			}
			energies(A->s, A->ex, x, f, row);
			if (pattern)
				row->force = clamp_force(A->s, f);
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
		dc_provenance_collect(&pv, A->p.threads);
		rc = dc_obs_out_write_tables(&A->obs, out, nrun ? run_rows : NULL, nrun, &pv, NULL,
		                             err);
	}
	if (rc == DC_OK)
		rc = dc_obs_out_write_figures(&A->obs, out, rows, A->nsnap, A->snap, A->nsnap, positions, A,
		                       err);
out:
	free(run_rows);
	free(rows);
	return rc;
}

static void on_kept(void *ctx, const char *path)
{
	fprintf(stderr, "dcone analyze: --force left %s/%s (not written by dcone)\n",
	        (const char *)ctx, path);
}

/* 1 if a and b are the same existing directory. */
static int same_dir(const char *a, const char *b)
{
	struct stat sa, sb;
	return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
	       sa.st_ino == sb.st_ino;
}

/* Where the analysis of dir (NULL: of dumps) may go: a new or empty OUT,
 * dir/analysis, or (force) a directory holding no run, after the files
 * dcone analyze writes are removed from it.  CLI_OK or the exit status. */
static int prepare_out(const char *dir, const char *out, int force)
{
	static const struct dc_out_name steps = { "steps.csv", "", 0 };
	char own[4200], err[DC_ERRLEN];
	const char *what = NULL;
	struct stat sb;

	if (stat(out, &sb) != 0)
		return CLI_OK;   /* absent: created; another error is the writer's to report */
	if (!S_ISDIR(sb.st_mode))
		return cli_usage_error("analyze", "-o %s: it exists and is not a directory", out);
	snprintf(own, sizeof own, "%s/analysis", dir ? dir : "");
	int is_own = dir && same_dir(out, own);
	if (!is_own && dc_out_is_rundir(out, &what))
		return cli_usage_error("analyze", "-o %s holds a dcone run (it has %s): an analysis "
		                       "goes into a new or empty directory, or into the run's own "
		                       "DIR/analysis, never into another run's directory", out,
		                       what);
	int has = dc_io_dir_has_entries(out);
	if (has < 0)
		return cli_error("analyze", "cannot read directory %s: %s", out, strerror(errno));
	if (!has || (is_own && !force))
		return CLI_OK;
	if (!force)
		return cli_usage_error("analyze", "-o %s is not empty: add --force to replace the "
		                       "analysis in it (only the files dcone analyze writes are "
		                       "removed)", out);
	int rc = dc_obs_out_clear(out, NULL, &steps, 1, NULL, on_kept, (void *)out, err);
	if (rc == DC_EINVAL)
		return cli_usage_error("analyze", "%s", err);
	return rc == DC_OK ? CLI_OK : cli_error("analyze", "%s", err);
}

int cmd_analyze(int argc, char **argv)
{
	enum { OPT_DUMP = 256, OPT_DATA, OPT_FORCE };
	static const struct option opts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "dump", required_argument, NULL, OPT_DUMP },
		{ "data", required_argument, NULL, OPT_DATA },
		{ "force", no_argument, NULL, OPT_FORCE },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 }
	};
	const char *out = NULL, *pattern = NULL, *data = NULL;
	char err[DC_ERRLEN], outbuf[4200], ini[4200];
	int c, rc, force = 0, lock_fd = -1;

	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:h", opts, NULL)) != -1) {
		switch (c) {
		case 'o': out = optarg; break;
		case OPT_DUMP: pattern = optarg; break;
		case OPT_DATA: data = optarg; break;
		case OPT_FORCE: force = 1; break;
		case 'h': fputs(usage, stdout); return CLI_OK;
		default: return cli_getopt_error("analyze", c, argv, opts);
		}
	}
	struct analyze A = { 0 };
	A.prov = malloc(sizeof *A.prov);
	if (!A.prov)
		return cli_error("analyze", "out of memory");
	dc_params_defaults(&A.p);
	dc_params_prov_init(A.prov);
	rc = DC_OK;
	if (!pattern) {
		if (data) {
			free(A.prov);
			return cli_usage_error("analyze", "--data goes with --dump");
		}
		if (argc - optind < 1 || strchr(argv[optind], '=')) {
			free(A.prov);
			return cli_usage_error("analyze", "expected one run directory (or --dump). See "
			                       "'dcone analyze -h'.");
		}
		A.dir = argv[optind];
		if (!out) {
			snprintf(outbuf, sizeof outbuf, "%s/analysis", A.dir);
			out = outbuf;
		}
		snprintf(ini, sizeof ini, "%s/case.ini", A.dir);
		rc = dc_params_load_ini(&A.p, A.prov, ini, err);
		/* the analysis' own parameters may change; the run's may not (the
		 * snapshots are of that sheet, ring and load) */
		static const char *const analysis_keys[] = { "cone_touch", "cone_angle" };
		for (int i = optind + 1; rc == DC_OK && i < argc; i++) {
			const char *eq = strchr(argv[i], '=');
			size_t len = eq ? (size_t)(eq - argv[i]) : 0;
			int ok = 0;
			for (size_t k = 0; k < sizeof analysis_keys / sizeof analysis_keys[0]; k++)
				ok |= len == strlen(analysis_keys[k]) &&
				      strncmp(argv[i], analysis_keys[k], len) == 0;
			if (!ok) {
				free(A.prov);
				return cli_usage_error("analyze", "'%s' (from the command line): after a run "
				                       "directory only the analysis parameters (cone_touch, "
				                       "cone_angle) "
				                       "may be given as KEY=VALUE; the run's own come from "
				                       "its case.ini", argv[i]);
			}
			rc = cli_params_assign(&A.p, A.prov, argv[i], err);
			if (rc != DC_OK) {
				free(A.prov);
				return cli_usage_error("analyze", "%s", err);  /* a bad value: the user's */
			}
		}
	} else {
		if (!out) {
			free(A.prov);
			return cli_usage_error("analyze", "--dump needs -o OUT");
		}
		for (int i = optind; rc == DC_OK && i < argc; i++) {
			const char *eq = strchr(argv[i], '=');
			if (!eq || eq == argv[i] || (size_t)(eq - argv[i]) >= CLI_PARAMS_KEY_MAX) {
				free(A.prov);
				return cli_usage_error("analyze", "expected KEY=VALUE, got '%s' (from the "
				                       "command line)", argv[i]);
			}
			rc = cli_params_assign(&A.p, A.prov, argv[i], err);
		}
		if (rc != DC_OK) {
			free(A.prov);
			return cli_usage_error("analyze", "%s", err);
		}
	}
	if (rc == DC_OK && dc_params_resolve(&A.p, A.prov, err) != DC_OK) {
		free(A.prov);
		return cli_usage_error("analyze", "%s", err);   /* a bad value: the user's */
	}
	/* a live run, or another analysis of it, holds DIR's lock */
	if (rc == DC_OK && A.dir) {
		rc = dc_dirlock_take(A.dir, dc_run_lock, DC_LOCK_FAIL, NULL, &lock_fd, err);
		if (rc == DC_EBUSY) {
			free(A.prov);
			return cli_usage_error("analyze", "%s", err);
		}
	}
	if (rc == DC_OK) {
		int st = prepare_out(A.dir, out, force);
		if (st != CLI_OK) {
			if (lock_fd >= 0)
				close(lock_fd);
			free(A.prov);
			return st;
		}
	}
	if (rc == DC_OK)
		rc = dc_experiment_create(&A.ex, &A.p, err);
	if (rc == DC_OK) {
		A.s = dc_experiment_sheet(A.ex);
		rc = analyze(&A, out, pattern, data, err);
	}
	if (A.obs_ready)
		dc_obs_out_free(&A.obs);
	dc_experiment_destroy(A.ex);
	free(A.snap);
	free(A.frames);
	free(A.prov);
	if (lock_fd >= 0)
		close(lock_fd);
	if (rc != DC_OK)
		return cli_error("analyze", "%s", err);
	printf("analysed %d snapshots into %s\n", A.nsnap, out);
	return CLI_OK;
}
