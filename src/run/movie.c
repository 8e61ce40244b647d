/* The movie of a run (run/movie.h).
 *
 * ffmpeg is started with posix_spawnp and an argument vector (no shell, so
 * a path with spaces or quotes is one argument, and "file:" in front of the
 * output keeps ffmpeg from reading a leading '-' as an option or "a:b" as a
 * protocol).  Its standard input is one end of a socket pair rather than a
 * pipe: send(MSG_NOSIGNAL) then reports a dead ffmpeg as EPIPE instead of
 * raising SIGPIPE, which would end the process with no message.  ffmpeg
 * runs in a process group of its own, with the default action of the stop
 * signals and none blocked: a Ctrl-C at the terminal reaches dcone only,
 * which ends ffmpeg with SIGTERM and removes FILE.tmp, so an interrupted
 * movie leaves nothing behind. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <plplot/plplot.h>

#include "dcone/experiment.h"
#include "io/atomic.h"
#include "io/dump.h"
#include "plot/plot.h"
#include "run/movie.h"
#include "run/obs_out.h"
#include "plot/plot3d.h"
#include "setup/setup.h"
#include "dcone/rundir.h"

extern char **environ;

/* The share of |S_pp| below the colour scale's end: a few particles at the
 * clamp's rim and the ring carry stresses many times the rest. */
static const double stress_quantile = 0.98;
/* fps = 0: the rate that makes the movie last about auto_seconds. */
static const double auto_seconds = 10.0;
enum { auto_fps_min = 2, auto_fps_max = 25 };

/* ---- ffmpeg -------------------------------------------------------------------- */

struct encoder {
	pid_t pid;        /* 0: not running */
	int fd;           /* our end of its standard input, -1: closed */
};

static int encoder_start(struct encoder *e, const char *prog, int fps, const char *tmp,
                         char *err)
{
	char rate[32], target[4200];
	snprintf(rate, sizeof rate, "%d", fps);
	if ((size_t)snprintf(target, sizeof target, "file:%s", tmp) >= sizeof target) {
		snprintf(err, DC_ERRLEN, "the movie's path is too long: %.300s", tmp);
		return DC_EINVAL;
	}
	char *argv[] = { (char *)prog, "-hide_banner", "-loglevel", "error", "-nostats",
	                 "-f", "image2pipe", "-framerate", rate, "-c:v", "png", "-i", "pipe:0",
	                 "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "20",
	                 "-movflags", "+faststart", "-f", "mp4", "-y", target, NULL };
	int sv[2];
	e->pid = 0;
	e->fd = -1;
	if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0)
		return dc_io_errno(err, "cannot make the pipe to", prog);
	posix_spawn_file_actions_t fa;
	posix_spawnattr_t at;
	sigset_t none, dfl;
	sigemptyset(&none);
	sigemptyset(&dfl);
	sigaddset(&dfl, SIGINT);
	sigaddset(&dfl, SIGTERM);
	sigaddset(&dfl, SIGHUP);
	sigaddset(&dfl, SIGPIPE);
	int rc = posix_spawn_file_actions_init(&fa);
	if (rc == 0 && (rc = posix_spawnattr_init(&at)) != 0)
		posix_spawn_file_actions_destroy(&fa);
	if (rc != 0) {
		close(sv[0]);
		close(sv[1]);
		snprintf(err, DC_ERRLEN, "cannot start %.300s: %s", prog, strerror(rc));
		return DC_EIO;
	}
	posix_spawn_file_actions_adddup2(&fa, sv[1], STDIN_FILENO);
	posix_spawn_file_actions_addclose(&fa, sv[0]);
	posix_spawn_file_actions_addclose(&fa, sv[1]);
	posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK |
	                              POSIX_SPAWN_SETSIGDEF);
	posix_spawnattr_setpgroup(&at, 0);
	posix_spawnattr_setsigmask(&at, &none);
	posix_spawnattr_setsigdefault(&at, &dfl);
	rc = posix_spawnp(&e->pid, prog, &fa, &at, argv, environ);
	posix_spawn_file_actions_destroy(&fa);
	posix_spawnattr_destroy(&at);
	close(sv[1]);
	if (rc != 0) {
		close(sv[0]);
		e->pid = 0;
		snprintf(err, DC_ERRLEN, "cannot start %.300s: %s%s", prog, strerror(rc),
		         rc == ENOENT ? " (install Debian's ffmpeg: scripts/install-deps.sh)" : "");
		return DC_EIO;
	}
	e->fd = sv[0];
	return DC_OK;
}

/* Waits for ffmpeg; DC_OK if it exited 0.  While stop is set it is ended
 * with SIGTERM. */
static int encoder_wait(struct encoder *e, const char *prog, const atomic_int *stop, char *err)
{
	if (e->fd >= 0)
		close(e->fd);
	e->fd = -1;
	if (e->pid <= 0)
		return DC_OK;
	int status = 0, termed = 0;
	for (;;) {
		pid_t r = waitpid(e->pid, &status, stop ? WNOHANG : 0);
		if (r == e->pid)
			break;
		if (r < 0 && errno != EINTR) {
			e->pid = 0;
			return dc_io_errno(err, "cannot wait for", prog);
		}
		if (r == 0) {
			if (!termed && atomic_load(stop)) {
				kill(-e->pid, SIGTERM);   /* its process group: ffmpeg and any child */
				termed = 1;
			}
			struct timespec ts = { 0, 20000000 };
			nanosleep(&ts, NULL);
		}
	}
	e->pid = 0;
	if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
		return DC_OK;
	if (WIFEXITED(status))
		snprintf(err, DC_ERRLEN, "%.300s exited with status %d (its messages are above)", prog,
		         WEXITSTATUS(status));
	else
		snprintf(err, DC_ERRLEN, "%.300s was ended by signal %d", prog,
		         WIFSIGNALED(status) ? WTERMSIG(status) : 0);
	return DC_EIO;
}

/* Ends ffmpeg (an error or a stop: what it wrote is not wanted). */
static void encoder_kill(struct encoder *e)
{
	if (e->fd >= 0)
		close(e->fd);
	e->fd = -1;
	if (e->pid > 0) {
		kill(-e->pid, SIGTERM);
		while (waitpid(e->pid, NULL, 0) < 0 && errno == EINTR)
			;
	}
	e->pid = 0;
}

/* Sends len bytes to ffmpeg.  If it takes them not all (EPIPE: it has
 * ended), err gets its exit status, or why the send failed.  DC_EINTR once
 * *stop is set (may be NULL), also while ffmpeg takes nothing. */
static int encoder_send(struct encoder *e, const unsigned char *b, size_t len, const char *prog,
                        const atomic_int *stop, char *err)
{
	while (len > 0) {
		struct pollfd pfd = { e->fd, POLLOUT, 0 };
		if (stop && atomic_load(stop)) {
			snprintf(err, DC_ERRLEN, "stopped");
			return DC_EINTR;
		}
		int ready = poll(&pfd, 1, 100);
		if (ready == 0 || (ready < 0 && errno == EINTR))
			continue;
		ssize_t w = ready < 0 ? -1 : send(e->fd, b, len, MSG_NOSIGNAL | MSG_DONTWAIT);
		if (w < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK))
			continue;
		if (w <= 0) {
			int rc = dc_io_errno(err, "cannot send a frame to", prog);
			if (errno == EPIPE || errno == ECONNRESET) {
				char why[DC_ERRLEN];
				if (encoder_wait(e, prog, NULL, why) != DC_OK)
					snprintf(err, DC_ERRLEN, "%s", why);
			}
			return rc;
		}
		b += w;
		len -= (size_t)w;
	}
	return DC_OK;
}

/* FILE.tmp, written and closed by ffmpeg, made durable and moved onto path:
 * with force by rename (replacing path), else by link, which refuses a
 * path that exists (one that appeared while the movie was made is kept). */
static int commit(const char *tmp, const char *path, int force, char *err)
{
	int fd = open(tmp, O_RDONLY);
	if (fd < 0)
		return dc_io_errno(err, "cannot open", tmp);
	int rc = fsync(fd) == 0 ? DC_OK : dc_io_errno(err, "cannot write", path);
	if (close(fd) != 0 && rc == DC_OK)
		rc = dc_io_errno(err, "cannot write", path);
	if (rc != DC_OK)
		return rc;
	if (force) {
		if (rename(tmp, path) != 0)
			return dc_io_errno(err, "cannot rename the movie onto", path);
	} else if (link(tmp, path) != 0) {
		if (errno == EEXIST) {
			snprintf(err, DC_ERRLEN, "%.300s appeared while the movie was made: kept "
			         "(--force replaces it)", path);
			return DC_EEXIST;
		}
		return dc_io_errno(err, "cannot create", path);
	} else if (unlink(tmp) != 0) {
		return dc_io_errno(err, "cannot remove", tmp);
	}
	return dc_io_sync_parent(path, err);
}

/* ---- the run ---------------------------------------------------------------------- */

struct movie {
	const struct dc_movie_opts *o;
	struct dc_setup su;
	int su_ready;
	struct dc_obs_out obs;
	int obs_ready;
	struct dc_step *rows;
	int nrows;
	struct dc_event *ev;
	int nev;
	int *frame_row;              /* rows of the frames (steps with a snapshot) */
	int nframe;
	struct dc_scene scene;
	int scene_ready;
	struct dc_camera cam;
	double box[6];
	struct dc_scale scale;
	double *x, *work;            /* 3n, n */
	double *eps, *force;         /* nrows: the force curve */
	double F_lo, F_hi, e_lo, e_hi;
	char title[256], label[256], scale_note[128];
};

static const double *frame_field(struct movie *M, const double *x)
{
	if (M->o->field != DC_MOVIE_FIELD_S_PP)
		return NULL;
	dc_obs_out_fields(&M->obs, x);
	return M->obs.S_pp;
}

static int read_frame(struct movie *M, int f, char *err)
{
	const struct dc_sheet *s = &M->su.sheet;
	return dc_snapshot_read(M->o->dir, M->rows[M->frame_row[f]].step, s->n,
	                        dc_dump_coord_max(s->p.R_p), M->x, err);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* The stress_quantile of |c| over the finite values (n). */
static double abs_quantile(int n, const double *c, double *work)
{
	int m = 0;
	for (int i = 0; i < n; i++)
		if (isfinite(c[i]))
			work[m++] = fabs(c[i]);
	if (m == 0)
		return 0;
	qsort(work, (size_t)m, sizeof *work, cmp_double);
	return work[(int)floor(stress_quantile * (m - 1))];
}

/* The first pass over the snapshots: the box and the colour scale that
 * every frame shares. */
static int scan_frames(struct movie *M, char *err)
{
	const int n = M->su.sheet.n;
	const int stress = M->o->field == DC_MOVIE_FIELD_S_PP;
	double smax = 0;
	dc_scene_box_init(&M->scene, M->box);
	if (stress) {
		snprintf(M->scale_note, sizeof M->scale_note,
		         "scale to the %.0fth percentile of |S#d#gf#gf#u|", 100 * stress_quantile);
		dc_scale_start(&M->scale, 1, "S#d#gf#gf#u [N/mm]");
		M->scale.note = M->scale_note;
	} else {
		dc_scale_start(&M->scale, 0, "z [mm]");
	}
	for (int f = 0; f < M->nframe; f++) {
		int rc = read_frame(M, f, err);
		if (rc != DC_OK)
			return rc;
		dc_scene_box_grow(&M->scene, M->x, M->box);
		if (stress)
			smax = fmax(smax, abs_quantile(n, frame_field(M, M->x), M->work));
		else
			dc_scale_grow(&M->scale, n, M->x + 2, 3);
	}
	if (stress) {
		M->scale.lo = -smax;
		M->scale.hi = smax;
	}
	dc_scale_finish(&M->scale);
	return DC_OK;
}

static void range_finite(int n, const double *v, double *lo, double *hi)
{
	*lo = INFINITY;
	*hi = -INFINITY;
	for (int i = 0; i < n; i++)
		if (isfinite(v[i])) {
			*lo = fmin(*lo, v[i]);
			*hi = fmax(*hi, v[i]);
		}
	if (!(*lo < *hi)) {
		*lo = isfinite(*lo) ? *lo - 1 : 0;
		*hi = isfinite(*hi) ? *hi + 1 : 1;
	}
}

static int movie_open(struct movie *M, char *err)
{
	const struct dc_movie_opts *o = M->o;
	struct dc_params p;
	int rc = dc_rundir_load_params(o->dir, &p, NULL, err);
	if (rc == DC_OK)
		rc = dc_setup_build(&M->su, &p, err);
	M->su_ready = rc == DC_OK;
	if (rc == DC_OK)
		rc = dc_obs_out_init(&M->obs, &M->su, 1, err);
	if (rc != DC_OK)
		return rc;
	M->obs_ready = 1;
	rc = dc_obs_out_load(&M->obs, o->dir, &M->rows, &M->nrows, err);
	if (rc == DC_OK) {
		struct dc_summary sum;
		rc = dc_obs_events(&M->obs.ser, &M->ev, &M->nev, &sum, err);
	}
	if (rc != DC_OK)
		return rc;
	const struct dc_sheet *s = &M->su.sheet;
	const size_t n = (size_t)s->n, nr = (size_t)(M->nrows > 0 ? M->nrows : 1);
	M->frame_row = malloc(nr * sizeof *M->frame_row);
	M->x = malloc(3 * n * sizeof *M->x);
	M->work = malloc(n * sizeof *M->work);
	M->eps = malloc(nr * sizeof *M->eps);
	M->force = malloc(nr * sizeof *M->force);
	if (!M->frame_row || !M->x || !M->work || !M->eps || !M->force) {
		snprintf(err, DC_ERRLEN, "out of memory for the movie of %.300s", o->dir);
		return DC_ENOMEM;
	}
	for (int k = 0; k < M->nrows; k++) {
		char path[4300];
		M->eps[k] = M->rows[k].eps;
		M->force[k] = M->rows[k].force;
		/* access, not fopen: opening a FIFO would wait for a writer */
		if (dc_snapshot_path(path, sizeof path, o->dir, M->rows[k].step, err) == DC_OK &&
		    access(path, F_OK) == 0)
			M->frame_row[M->nframe++] = k;
	}
	if (M->nframe < 1) {
		snprintf(err, DC_ERRLEN, "%.300s/snapshots holds no snapshot of a step of its "
		         "steps.csv: no frame to show", o->dir);
		return DC_EINVAL;
	}
	range_finite(M->nrows, M->eps, &M->e_lo, &M->e_hi);
	range_finite(M->nrows, M->force, &M->F_lo, &M->F_hi);
	M->F_lo = fmin(M->F_lo, 0.0);
	M->F_hi += 0.05 * (M->F_hi - M->F_lo);
	M->e_lo = fmin(M->e_lo, 0.0);
	M->e_hi += 0.03 * (M->e_hi - M->e_lo);   /* room for the marker at the end */
	rc = dc_scene_init(&M->scene, &M->su.support, &M->obs.ob.ring, 0.9 * M->obs.ob.ring.reach, err);
	if (rc != DC_OK)
		return rc;
	M->scene_ready = 1;
	M->cam = o->view == DC_MOVIE_VIEW_TOP ? dc_camera_top : dc_camera_oblique;
	snprintf(M->title, sizeof M->title,
	         "R#dp#u = %g mm, R#dr#u = %g mm, R#dc#u = %g mm, h = %g mm, E = %g MPa", p.R_p,
	         p.R_r, p.R_c, p.h, p.E);
	return scan_frames(M, err);
}

static void movie_close(struct movie *M)
{
	if (M->scene_ready)
		dc_scene_free(&M->scene);
	if (M->obs_ready)
		dc_obs_out_free(&M->obs);
	if (M->su_ready)
		dc_setup_free(&M->su);
	free(M->rows);
	free(M->ev);
	free(M->frame_row);
	free(M->x);
	free(M->work);
	free(M->eps);
	free(M->force);
}

/* ---- a frame ---------------------------------------------------------------------- */

struct frame_draw {
	const struct movie *M;
	const struct dc_view *v;
	int row;                    /* of the frame's step */
};

/* The force curve: all of it in grey, up to the frame's step in blue, the
 * cone events dashed, a marker at the step. */
static void draw_force(const struct movie *M, int row)
{
	plvpor(0.70, 0.97, 0.16, 0.80);
	plwind(M->e_lo, M->e_hi, M->F_lo, M->F_hi);
	plcol0(1);
	plwidth(1);
	plbox("bcnst", 0, 0, "bcnstv", 0, 0);
	pllab("#ge", "force F [N]", "");
	for (int k = 0; k < M->nev; k++) {
		PLFLT ex[2] = { M->ev[k].eps, M->ev[k].eps }, ey[2] = { M->F_lo, M->F_hi };
		plcol0(15);
		pllsty(2);
		plline(2, ex, ey);
		pllsty(1);
	}
	plcol0(15);
	plline(M->nrows, M->eps, M->force);
	plcol0(3);
	plwidth(2.5);
	plline(row + 1, M->eps, M->force);
	plwidth(1);
	if (isfinite(M->force[row])) {
		PLFLT px = M->eps[row], py = M->force[row];
		plcol0(2);
		plssym(0, 2.5);
		plpoin(1, &px, &py, 17);
	}
	plcol0(1);
}

static void draw_frame(void *ctx)
{
	const struct frame_draw *F = ctx;
	const struct movie *M = F->M;
	pladv(0);
	plschr(0, 0.9);
	plvpor(0, 1, 0, 1);
	plwind(0, 1, 0, 1);
	plmtex("t", -1.6, 0.5, 0.5, M->title);
	dc_view_draw(F->v, 0.01, 0.64, 0.07, 0.80, M->label, &M->scale);
	draw_force(M, F->row);
}

static int send_frame(struct movie *M, struct encoder *enc, int f, const char *prog, char *err)
{
	int rc = read_frame(M, f, err);
	if (rc != DC_OK)
		return rc;
	const int row = M->frame_row[f];
	const struct dc_obs_series *ser = &M->obs.ser;
	if (row < ser->n)
		snprintf(M->label, sizeof M->label,
		         "step %d: #ge = %.3f, F = %.4g N, n#dw#u = %d, %d cone%s", M->rows[row].step,
		         M->rows[row].eps, M->rows[row].force, ser->n_w[row], ser->n_cones[row],
		         ser->n_cones[row] == 1 ? "" : "s");
	else
		snprintf(M->label, sizeof M->label, "step %d: #ge = %.3f, F = %.4g N",
		         M->rows[row].step, M->rows[row].eps, M->rows[row].force);
	struct dc_view v;
	rc = dc_view_build(&v, &M->scene, &M->cam, M->x, frame_field(M, M->x), &M->scale, M->box,
	                   err);
	if (rc != DC_OK)
		return rc;
	unsigned char *png = NULL;
	size_t len = 0;
	char what[64];
	snprintf(what, sizeof what, "frame %d of the movie", f + 1);
	struct frame_draw F = { M, &v, row };
	rc = dc_plot_png(what, DC_MOVIE_W, DC_MOVIE_H, draw_frame, &F, &png, &len, err);
	dc_view_free(&v);
	if (rc == DC_OK)
		rc = encoder_send(enc, png, len, prog, M->o->stop, err);
	free(png);
	return rc;
}

/* Frames per second for a movie of about auto_seconds, within
 * [auto_fps_min, auto_fps_max]. */
static int auto_fps(int nframe)
{
	int fps = (int)lround(nframe / auto_seconds);
	return fps < auto_fps_min ? auto_fps_min : fps > auto_fps_max ? auto_fps_max : fps;
}

int dc_movie_make(const struct dc_movie_opts *o, int *nframes, int *fps_used, char *err)
{
	char out[4200], tmp[4300];
	const char *prog = o->ffmpeg ? o->ffmpeg : "ffmpeg";
	struct stat sb;
	if (nframes)
		*nframes = 0;
	if (fps_used)
		*fps_used = 0;
	if (o->fps < 0) {
		snprintf(err, DC_ERRLEN, "fps = %d must be 0 (auto) or more", o->fps);
		return DC_EINVAL;
	}
	if ((size_t)snprintf(out, sizeof out, "%s", o->out ? o->out : "") >= sizeof out ||
	    (!o->out && (size_t)snprintf(out, sizeof out, "%s/movie.mp4", o->dir) >= sizeof out)) {
		snprintf(err, DC_ERRLEN, "the movie's path is too long: %.300s", o->out ? o->out : o->dir);
		return DC_EINVAL;
	}
	snprintf(tmp, sizeof tmp, "%s.tmp", out);
	if (!o->force && lstat(out, &sb) == 0) {
		snprintf(err, DC_ERRLEN, "%.300s exists: dcone movie does not replace it "
		         "(--force does)", out);
		return DC_EEXIST;
	}
	struct movie M;
	memset(&M, 0, sizeof M);
	M.o = o;
	/* FILE.tmp made here first (a stale one removed, never followed), so
	 * that a directory that cannot take it fails before any frame is drawn */
	int rc = DC_OK, fd = -1;
	if (unlink(tmp) != 0 && errno != ENOENT)
		rc = dc_io_errno(err, "cannot remove the stale", tmp);
	else if ((fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666)) < 0)
		rc = dc_io_errno(err, "cannot create", tmp);
	else if (close(fd) != 0)
		rc = dc_io_errno(err, "cannot create", tmp);
	if (rc != DC_OK)
		return rc;
	rc = movie_open(&M, err);
	struct encoder enc = { 0, -1 };
	int fps = o->fps > 0 ? o->fps : auto_fps(M.nframe);
	if (rc == DC_OK)
		rc = encoder_start(&enc, prog, fps, tmp, err);
	if (rc == DC_OK && o->progress)
		o->progress(o->ctx, 0, M.nframe);
	int f = 0;
	for (; rc == DC_OK && f < M.nframe; f++) {
		if (o->stop && atomic_load(o->stop)) {
			snprintf(err, DC_ERRLEN, "stopped after %d of %d frames: %.300s not written", f,
			         M.nframe, out);
			rc = DC_EINTR;
			break;
		}
		rc = send_frame(&M, &enc, f, prog, err);
		if (rc == DC_EINTR)
			snprintf(err, DC_ERRLEN, "stopped at frame %d of %d: %.300s not written", f + 1,
			         M.nframe, out);
		if (rc == DC_OK && o->progress)
			o->progress(o->ctx, f + 1, M.nframe);
	}
	if (rc == DC_OK) {
		rc = encoder_wait(&enc, prog, o->stop, err);
		if (rc != DC_OK && o->stop && atomic_load(o->stop)) {
			snprintf(err, DC_ERRLEN, "stopped while ffmpeg finished: %.300s not written", out);
			rc = DC_EINTR;
		}
	}
	encoder_kill(&enc);
	if (rc == DC_OK)
		rc = commit(tmp, out, o->force, err);
	if (rc != DC_OK)
		unlink(tmp);   /* best effort: the error that matters is in err */
	if (rc == DC_OK && nframes)
		*nframes = M.nframe;
	if (rc == DC_OK && fps_used)
		*fps_used = fps;
	movie_close(&M);
	return rc;
}
