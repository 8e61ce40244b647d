/* Figures as PNG, PDF or SVG files (by the path's extension), drawn with
 * PLplot's cairo devices (pngcairo, pdfcairo, svgcairo; io.h).
 *
 * PLplot keeps its state in the process, not in an object of the caller:
 * the current stream (plsstrm/plmkstrm), the exit handler (plsexit), the
 * driver table and the fonts it loads once, and plinit's switch of
 * LC_NUMERIC to "C" and back (plsave_set_locale).  So one figure is drawn
 * at a time in the process: the figure lock (pl_lock) is held from
 * fig_begin to the end of the page, and every PLplot call of the library
 * is made under it (plot.c, plot3d.c and movie.c draw through the
 * functions here; provenance.c's plgver only copies a constant).
 *
 * What is the figure's own is in its struct fig.  PLplot reports a fatal
 * error by calling exit() after its exit handler; the handler installed
 * here jumps back into the figure function instead (fig->jump), which then
 * returns DC_EIO with PLplot's message.  The handler gets no pointer to
 * pass the figure through, and PLplot 5.15 has no per-stream user pointer
 * to read back in it (plsError's pointers are write-only, plgfile gives
 * only the FILE), so the handler finds the figure through pl_fig, the
 * figure this thread draws: thread-local, so that a PLplot error of
 * another thread (a host program's own plot, outside the lock) never
 * jumps into this thread's frame; there pl_fig is NULL and the handler
 * returns, and PLplot exits as it would without dcone.  An aborted
 * operation (plabort) writes its message into the figure's pl_err
 * (plsError) instead of stderr.
 *
 * PLplot still writes some warnings straight to stderr (plwarn; the data
 * files it does not find where PLPLOT_LIB points), and so do the font
 * libraries under the cairo devices, with no option to turn them off.
 * The library leaves the process's stderr alone: a program that owns its
 * process silences them around each figure with dc_plot_set_guard (the
 * dcone program does, cli/cli_quiet.c).
 *
 * PLplot writes the PNG through a FILE of its own and checks neither its
 * writes nor its fclose, so a full disk used to leave an empty or truncated
 * figure behind with no error.  Here PLplot draws into a memory stream
 * (open_memstream, handed to it by plsfile and taken back before plend1),
 * and the complete PNG is then written by dc_atomic_write_data like every
 * other file: PATH.tmp, each write checked, fsync, rename onto PATH.  A
 * figure that cannot be written leaves the old PATH as it was and no
 * PATH.tmp, and says why: "cannot write PATH: No space left on device". */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot/plplot.h>

#include "io/atomic.h"
#include "plot/plot.h"

struct fig {
	const char *path;
	FILE *mem;              /* the file as PLplot writes it (open_memstream) */
	char *png;              /* its bytes (PNG, PDF or SVG), valid once mem is closed */
	enum dc_plot_format fmt;
	size_t len;
	int drawing;            /* 1 from fig_begin to the end of the page: pl_lock held */
	jmp_buf jump;           /* where a PLplot error comes back (setjmp in the figure function) */
	char msg[256];          /* the message of PLplot's exit */
	PLINT pl_code;          /* plsError: 1 once an operation was aborted, */
	char pl_err[2048];      /* and its message */
};

/* The figure lock, the program's guard around each figure (read and
 * written under the lock), and the figure this thread draws. */
static pthread_mutex_t pl_lock = PTHREAD_MUTEX_INITIALIZER;
static struct dc_plot_guard pl_guard;
static _Thread_local struct fig *pl_fig;

void dc_plot_set_guard(const struct dc_plot_guard *g)
{
	pthread_mutex_lock(&pl_lock);
	pl_guard = g ? *g : (struct dc_plot_guard){ 0 };
	pthread_mutex_unlock(&pl_lock);
}

static int pl_exit_handler(PLCHAR_VECTOR msg)
{
	struct fig *f = pl_fig;
	if (!f)
		return 1;
	snprintf(f->msg, sizeof f->msg, "%s", msg ? msg : "unknown error");
	longjmp(f->jump, 1);
}

/* The memory stream for the PNG, the lock and PLplot's exit handler. */
static int fig_begin(struct fig *f, const char *path, char *err)
{
	f->path = path;
	f->fmt = dc_plot_format_of(path);
	f->png = NULL;
	f->len = 0;
	f->drawing = 0;
	f->msg[0] = '\0';
	f->pl_code = 0;
	f->pl_err[0] = '\0';
	f->mem = open_memstream(&f->png, &f->len);
	if (!f->mem) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: out of memory for the figure", path);
		return DC_ENOMEM;
	}
	pthread_mutex_lock(&pl_lock);
	f->drawing = 1;
	pl_fig = f;
	if (pl_guard.enter)
		pl_guard.enter(pl_guard.ctx);
	plsexit(pl_exit_handler);
	return DC_OK;
}

/* After setjmp(f->jump): the PLplot stream itself, writing into f->mem. */
static void fig_init(struct fig *f, int w, int h)
{
	PLINT strm;
	plmkstrm(&strm);
	plsError(&f->pl_code, f->pl_err);
	static const char *const device[DC_PLOT_NFORMAT] = {
		[DC_PLOT_PNG] = "pngcairo", [DC_PLOT_PDF] = "pdfcairo", [DC_PLOT_SVG] = "svgcairo"
	};
	plsdev(device[f->fmt]);
	plsfile(f->mem);
	plspage(0.0, 0.0, w, h, 0, 0);
	plscolbg(255, 255, 255);
	plinit();
	plscol0(1, 0, 0, 0);
	plscol0(2, 200, 30, 30);
	plscol0(3, 30, 90, 200);
	plscol0(4, 30, 150, 60);
	plscol0(15, 120, 120, 120);
	plcol0(1);
	plfontld(1);
}

/* The page is done with (drawn or failed): PLplot is the next figure's. */
static void fig_undraw(struct fig *f)
{
	if (!f->drawing)
		return;
	plsexit(NULL);
	if (pl_guard.leave)
		pl_guard.leave(pl_guard.ctx);
	pl_fig = NULL;
	f->drawing = 0;
	pthread_mutex_unlock(&pl_lock);
}

static void fig_release(struct fig *f)
{
	fig_undraw(f);
	if (f->mem)
		fclose(f->mem);
	f->mem = NULL;
	free(f->png);
	f->png = NULL;
}

/* A whole PNG: its signature first and its IEND chunk last (pngcairo
 * writes the file at the end of the page; anything else is a PLplot that
 * wrote elsewhere or not at all); a whole PDF: "%PDF-" first, "%%EOF" at
 * the end; a whole SVG: "<?xml" first, "</svg>" at the end (pdfcairo and
 * svgcairo write at plend1). */
static int ends_with(const unsigned char *b, size_t n, const char *tail)
{
	size_t t = strlen(tail);
	while (n > 0 && (b[n - 1] == '\n' || b[n - 1] == '\r' || b[n - 1] == ' '))
		n--;
	return n >= t && memcmp(b + n - t, tail, t) == 0;
}

static int file_complete(enum dc_plot_format fmt, const unsigned char *b, size_t n)
{
	if (fmt == DC_PLOT_PDF)
		return n > 5 && memcmp(b, "%PDF-", 5) == 0 && ends_with(b, n, "%%EOF");
	if (fmt == DC_PLOT_SVG)
		return n > 5 && memcmp(b, "<?xml", 5) == 0 && ends_with(b, n, "</svg>");
	static const unsigned char sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
	static const unsigned char iend[12] = { 0, 0, 0, 0, 'I', 'E', 'N', 'D',
	                                        0xae, 0x42, 0x60, 0x82 };
	return n >= sizeof sig + sizeof iend && memcmp(b, sig, sizeof sig) == 0 &&
	       memcmp(b + n - sizeof iend, iend, sizeof iend) == 0;
}

/* The page done: f->png, f->len hold the complete PNG (DC_OK), or err says
 * why not.  The caller releases f (fig_release) either way. */
static int fig_finish(struct fig *f, char *err)
{
	pleop();          /* pngcairo writes the PNG into f->mem here, */
	plsfile(NULL);    /* then the stream is ours again: plend1 must not close it */
	plend1();         /* pdfcairo and svgcairo here */
	fig_undraw(f);
	FILE *m = f->mem;
	f->mem = NULL;
	int bad = ferror(m);
	if (fclose(m) != 0)
		bad = 1;
	if (bad) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: out of memory for the figure", f->path);
		return DC_ENOMEM;
	}
	if (!file_complete(f->fmt, (const unsigned char *)f->png, f->len)) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: PLplot wrote no complete %s "
		         "(%zu bytes)", f->path, dc_plot_format_name(f->fmt), f->len);
		return DC_EIO;
	}
	return DC_OK;
}

static int fig_end(struct fig *f, char *err)
{
	int rc = fig_finish(f, err);
	if (rc == DC_OK)
		rc = dc_atomic_write_data(f->path, f->png, f->len, err);
	fig_release(f);
	return rc;
}

/* After a PLplot exit: its stream is left as it is (PLplot's state after
 * an exit is not known, so plend1 is not called); the next figure's
 * plmkstrm takes a stream of its own, and the abandoned one, whose
 * plsError pointers are f's, is never made current again. */
static int fig_fail(struct fig *f, char *err)
{
	plsfile(NULL);    /* the failed stream must not write into or close f->mem */
	fig_release(f);
	snprintf(err, DC_ERRLEN, "cannot draw %.300s: PLplot: %.180s", f->path, f->msg);
	return DC_EIO;
}

/* A page drawn by draw(ctx) into memory (dc_plot_png, dc_plot_draw).  draw
 * must not allocate: a PLplot error jumps out of it. */
static int fig_draw(struct fig *f, const char *what, int w, int h, dc_plot_draw_fn draw,
                    void *ctx, char *err)
{
	int rc = fig_begin(f, what, err);
	if (rc != DC_OK)
		return rc;
	if (setjmp(f->jump))
		return fig_fail(f, err);
	fig_init(f, w, h);
	draw(ctx);
	rc = fig_finish(f, err);
	if (rc != DC_OK)
		fig_release(f);
	return rc;
}

int dc_plot_png(const char *what, int w, int h, dc_plot_draw_fn draw, void *ctx,
                unsigned char **png, size_t *len, char *err)
{
	struct fig f;
	*png = NULL;
	*len = 0;
	int rc = fig_draw(&f, what, w, h, draw, ctx, err);
	if (rc != DC_OK)
		return rc;
	*png = (unsigned char *)f.png;
	*len = f.len;
	f.png = NULL;
	fig_release(&f);
	return DC_OK;
}

int dc_plot_draw(const char *path, int w, int h, dc_plot_draw_fn draw, void *ctx, char *err)
{
	struct fig f;
	int rc = fig_draw(&f, path, w, h, draw, ctx, err);
	if (rc != DC_OK)
		return rc;
	rc = dc_atomic_write_data(path, f.png, f.len, err);
	fig_release(&f);
	return rc;
}

const char *dc_plot_format_name(enum dc_plot_format f)
{
	static const char *const name[DC_PLOT_NFORMAT] = { "png", "pdf", "svg" };
	return f >= 0 && f < DC_PLOT_NFORMAT ? name[f] : "png";
}

int dc_plot_format_parse(const char *name)
{
	for (int f = 0; f < DC_PLOT_NFORMAT; f++)
		if (strcmp(name, dc_plot_format_name((enum dc_plot_format)f)) == 0)
			return f;
	return -1;
}

enum dc_plot_format dc_plot_format_of(const char *path)
{
	const char *dot = strrchr(path, '.');
	int f = dot ? dc_plot_format_parse(dot + 1) : -1;
	return f < 0 ? DC_PLOT_PNG : (enum dc_plot_format)f;
}

static void range(int n, const double *v, double *lo, double *hi)
{
	*lo = INFINITY;
	*hi = -INFINITY;
	for (int i = 0; v && i < n; i++)
		if (isfinite(v[i])) {
			if (v[i] < *lo) *lo = v[i];
			if (v[i] > *hi) *hi = v[i];
		}
	if (!(*lo <= *hi)) {
		*lo = 0;
		*hi = 1;
	}
	if (*hi - *lo < 1e-300 || *hi - *lo < 1e-12 * fabs(*hi)) {
		double m = fabs(*hi) > 0 ? 0.05 * fabs(*hi) : 1.0;
		*lo -= m;
		*hi += m;
	}
}

/* A polyline through the finite points of (x, y); logy: through log10 y of
 * the positive ones. */
static void line_finite(int n, const double *x, const double *y, int logy)
{
	PLFLT *px = malloc((size_t)(n > 0 ? n : 1) * sizeof *px);
	PLFLT *py = malloc((size_t)(n > 0 ? n : 1) * sizeof *py);
	if (!px || !py) {
		free(px);
		free(py);
		return;
	}
	int m = 0;
	for (int i = 0; i <= n; i++) {
		double v = i < n ? y[i] : NAN;
		if (logy)
			v = v > 0 ? log10(v) : NAN;
		if (i < n && isfinite(x[i]) && isfinite(v)) {
			px[m] = x[i];
			py[m] = v;
			m++;
		} else {
			if (m > 1)
				plline(m, px, py);
			else if (m == 1)
				plpoin(1, px, py, 17);
			m = 0;
		}
	}
	free(px);
	free(py);
}

/* ---- axes with their own tick labels ----------------------------------------- */

/* An axis from lo to hi in world coordinates: the values, or (logscale)
 * their log10. */
struct axis {
	double lo, hi;
	int logscale;
};

enum { TICK_CAP = 40 };

/* 1, 2 or 5 times a power of ten, the first at least x. */
static double nice_step(double x)
{
	double p = pow(10.0, floor(log10(x)));
	double m = x / p;
	return (m <= 1.0 ? 1.0 : m <= 2.0 ? 2.0 : m <= 5.0 ? 5.0 : 10.0) * p;
}

/* Linear ticks between lo and hi, about `want` of them, in t (values). */
static int linear_ticks(double lo, double hi, int want, double *t)
{
	double step = nice_step((hi - lo) / want);
	int n = 0;
	for (double v = ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step && n < TICK_CAP;
	     v += step)
		t[n++] = fabs(v) < 1e-9 * step ? 0.0 : v;
	return n;
}

/* The tick values of an axis (values, not logs): a linear axis on a nice
 * grid; a log axis at its decades, with 2 and 5 when it spans under three
 * decades, every digit under one and a half, and on a nice linear grid
 * when it spans under half a decade (so that there are always several). */
static int axis_ticks(const struct axis *a, double *t)
{
	if (!a->logscale)
		return linear_ticks(a->lo, a->hi, 7, t);
	double span = a->hi - a->lo;
	if (span < 0.5)
		return linear_ticks(pow(10.0, a->lo), pow(10.0, a->hi), 5, t);
	static const double m1[] = { 1 }, m125[] = { 1, 2, 5 },
	                    m9[] = { 1, 2, 3, 4, 5, 6, 7, 8, 9 };
	const double *m = span < 1.5 ? m9 : span < 3 ? m125 : m1;
	int nm = span < 1.5 ? 9 : span < 3 ? 3 : 1, every = span > 8 ? 2 : 1, n = 0;
	for (int d = (int)floor(a->lo); d <= (int)ceil(a->hi) && n < TICK_CAP; d++) {
		if (d % every)
			continue;
		for (int j = 0; j < nm && n < TICK_CAP; j++) {
			double v = m[j] * pow(10.0, d), w = log10(v);
			if (w >= a->lo - 1e-9 && w <= a->hi + 1e-9)
				t[n++] = v;
		}
	}
	return n;
}

int dc_plot_axis_ticks(double lo, double hi, int logscale, double *t, int cap)
{
	double all[TICK_CAP];
	struct axis a = { logscale ? log10(lo) : lo, logscale ? log10(hi) : hi, logscale };
	if (!(a.lo < a.hi) || !isfinite(a.lo) || !isfinite(a.hi))
		return 0;
	int n = axis_ticks(&a, all);
	for (int k = 0; k < n && k < cap; k++)
		t[k] = all[k];
	return n < cap ? n : cap;
}

/* A tick value: a power of ten beyond 1000 or below 0.001 as 10^k, else
 * its digits. */
static void tick_label(double v, char *s, size_t len)
{
	double e = v > 0 ? log10(v) : 0;
	if (v > 0 && fabs(e - round(e)) < 1e-9 && fabs(e) >= 3)
		snprintf(s, len, "10#u%d#d", (int)round(e));
	else
		snprintf(s, len, "%.4g", v);
}

/* The ticks and labels of one side: 'b' (x, below), 'l' (y, left) or 'r'
 * (y, right), with the axis label at `off` character heights.  The
 * current window is a's range on that side. */
static void draw_axis(char side, const struct axis *a, const struct axis *other,
                      const char *label, double off)
{
	double t[TICK_CAP];
	int n = axis_ticks(a, t);
	double tick = 0.015 * (other->hi - other->lo);
	char s[48];
	/* A label is left out where it would touch one drawn: on the x axis
	 * their half-widths and half a character between them (a digit of the
	 * figures' font is about 0.65 of the character height wide), on a y
	 * axis a line and a fifth; never closer than 4.5 % of the axis.  On a
	 * log axis the decades are placed first, so a label between them gives
	 * way to a decade, not a decade to it. */
	PLFLT def, ht, sx0, sx1, sy0, sy1, vx0, vx1, vy0, vy1;
	plgchr(&def, &ht);
	plgspa(&sx0, &sx1, &sy0, &sy1);
	plgvpd(&vx0, &vx1, &vy0, &vy1);
	const double along = side == 'b' ? (vx1 - vx0) * (sx1 - sx0) : (vy1 - vy0) * (sy1 - sy0);
	double frac[TICK_CAP];
	size_t len[TICK_CAP];
	int keep[TICK_CAP];
	for (int k = 0; k < n; k++) {
		double w = a->logscale ? log10(t[k]) : t[k];
		frac[k] = (w - a->lo) / (a->hi - a->lo);
		tick_label(t[k], s, sizeof s);
		len[k] = strstr(s, "#u") ? 4 : strlen(s);
		keep[k] = 0;
	}
	for (int pass = 0; pass < 2; pass++)
		for (int k = 0; k < n; k++) {
			int decade = a->logscale && fabs(log10(t[k]) - round(log10(t[k]))) < 1e-9;
			if (keep[k] || (pass == 0 && !decade))
				continue;
			int room_ok = 1;
			for (int j = 0; j < n && room_ok; j++) {
				if (!keep[j])
					continue;
				double room = side == 'b' ? ((double)(len[j] + len[k]) / 2 + 0.5) * 0.65 * ht
				                          : 1.2 * ht;
				double gap = along > 0 ? fmax(0.045, room / along) : 0.045;
				room_ok = fabs(frac[k] - frac[j]) >= gap;
			}
			keep[k] = room_ok;
		}
	for (int k = 0; k < n; k++) {
		double w = a->logscale ? log10(t[k]) : t[k];
		tick_label(t[k], s, sizeof s);
		if (!keep[k])
			s[0] = '\0';
		if (side == 'b') {
			PLFLT x[2] = { w, w }, y[2] = { other->lo, other->lo + tick };
			PLFLT y2[2] = { other->hi, other->hi - tick };
			plline(2, x, y);
			plline(2, x, y2);
			plmtex("b", 1.4, frac[k], 0.5, s);
		} else {
			PLFLT y[2] = { w, w }, x[2] = { other->lo, other->lo + tick };
			PLFLT x2[2] = { other->hi, other->hi - tick };
			plline(2, x, y);
			plline(2, x2, y);
			plmtex(side == 'l' ? "lv" : "rv", 0.6, frac[k], side == 'l' ? 1.0 : 0.0, s);
		}
	}
	if (label && label[0])
		plmtex(side == 'b' ? "b" : side == 'l' ? "l" : "r", off, 0.5, 0.5, label);
}

/* The widest tick label of an axis in characters (to place its label). */
static int axis_label_width(const struct axis *a)
{
	double t[TICK_CAP];
	int n = axis_ticks(a, t), w = 0;
	char s[48];
	for (int k = 0; k < n; k++) {
		tick_label(t[k], s, sizeof s);
		int l = strstr(s, "#u") ? 4 : (int)strlen(s);
		if (l > w)
			w = l;
	}
	return w;
}

/* The window, the frame and both axes in the current viewport. */
static void frame(const struct axis *x, const struct axis *y, const char *xlabel,
                  const char *ylabel)
{
	plwind(x->lo, x->hi, y->lo, y->hi);
	plcol0(1);
	plwidth(1);
	plbox("bc", 0, 0, "bc", 0, 0);
	draw_axis('b', x, y, xlabel, 3.0);
	draw_axis('l', y, x, ylabel, 2.0 + 0.8 * axis_label_width(y));
}

/* ---- force and energy ------------------------------------------------------------ */

/* The events as numbered dashed lines from y0 to y1 (the numbers above
 * the axes, staggered where they crowd), with a diamond at the force
 * where known if `points`. */
static void mark_events(const struct dc_plot_series *s, const struct axis *x,
                        const struct axis *y, int points)
{
	double last = -INFINITY;
	int row = 0;
	for (int k = 0; k < s->nev; k++) {
		PLFLT ex[2] = { s->ev_eps[k], s->ev_eps[k] }, ey[2] = { y->lo, y->hi };
		plcol0(15);
		pllsty(2);
		plwidth(1);
		plline(2, ex, ey);
		pllsty(1);
		plcol0(2);
		if (points && isfinite(s->ev_force[k])) {
			PLFLT px = s->ev_eps[k], py = s->ev_force[k];
			plssym(0, 1.5);
			plpoin(1, &px, &py, 18);
		}
		double frac = (s->ev_eps[k] - x->lo) / (x->hi - x->lo);
		row = frac - last < 0.025 ? row + 1 : 0;
		if (row > 3)
			row = 0;
		last = frac;
		char num[16];
		snprintf(num, sizeof num, "%d", k + 1);
		plschr(0, 0.9);
		plmtex("t", 0.5 + 1.1 * row, frac, 0.5, num);
		plschr(0, 1.1);
	}
}

/* The legend beside the axes (the viewport's right, from its top): one
 * line each, in colour col[k] (0: no sample). */
static void legend_right(int n, const char *const *text, const int *col)
{
	plschr(0, 0.95);
	for (int k = 0; k < n; k++) {
		plcol0(col[k] ? col[k] : 1);
		plmtex("rv", 1.5, 1.0 - 0.06 * (k + 0.5), 0.0, text[k]);
	}
	plcol0(1);
	plschr(0, 1.1);
}

/* The eps axis's label: eps as the run defines it. */
static const char *eps_axis(const struct dc_plot_series *s)
{
	return s->eps_of_R_r ? "confinement #ge = d/R#dr#u" : "confinement #ge = d/(R#dr#u - R#dc#u)";
}

int dc_plot_force(const char *path, const struct dc_plot_series *s, char *err)
{
	struct fig f;
	struct axis x, y;
	int rc = fig_begin(&f, path, err);
	if (rc != DC_OK)
		return rc;
	if (setjmp(f.jump))
		return fig_fail(&f, err);
	fig_init(&f, 1150, 700);
	range(s->n, s->eps, &x.lo, &x.hi);
	range(s->n, s->force, &y.lo, &y.hi);
	y.lo = fmin(y.lo, 0.0);
	y.hi += 0.05 * (y.hi - y.lo);
	x.logscale = y.logscale = 0;
	pladv(0);
	plschr(0, 1.1);
	plvpor(0.09, 0.64, 0.14, 0.88);
	char ylab[96], title[80];
	const char *on = s->load_on ? s->load_on : "clamp";
	snprintf(ylab, sizeof ylab, "force on the %s F [N]", on);
	snprintf(title, sizeof title, "force on the %s", on);
	frame(&x, &y, eps_axis(s), ylab);
	plmtex("t", 3.0, 0.5, 0.5, title);
	plcol0(3);
	plwidth(2);
	line_finite(s->n, s->eps, s->force, 0);
	plwidth(1);
	mark_events(s, &x, &y, 1);
	enum { NLEG = 18 };
	char buf[NLEG][96];
	const char *text[NLEG];
	int col[NLEG], nl = 0;
	snprintf(buf[nl], sizeof buf[nl], "\xe2\x80\x94 F(#ge)");
	col[nl++] = 3;
	if (isfinite(s->F_c)) {
		PLFLT px = s->eps_c, py = s->F_c;
		plcol0(4);
		plssym(0, 2.0);
		plpoin(1, &px, &py, 5);
		PLFLT hx[2] = { x.lo, s->eps_c }, hy[2] = { s->F_c, s->F_c };
		pllsty(3);
		plline(2, hx, hy);
		pllsty(1);
		plschr(0, 1.0);
		plptex(s->eps_c - 0.015 * (x.hi - x.lo), s->F_c + 0.03 * (y.hi - y.lo), 1, 0, 1.0,
		       "F#dc#u");
		plschr(0, 1.1);
		snprintf(buf[nl], sizeof buf[nl], "\xc3\x97 F#dc#u = %.4g N at #ge#dc#u = %.3g", s->F_c,
		         s->eps_c);
		col[nl++] = 4;
	}
	if (s->nev > 0) {
		snprintf(buf[nl], sizeof buf[nl], "\xe2\x98\x85 events (dashed, numbered):");
		col[nl++] = 2;
	}
	for (int k = 0; k < s->nev && nl < NLEG; k++) {
		if (nl == NLEG - 1 && k < s->nev - 1) {
			snprintf(buf[nl], sizeof buf[nl], "  ... %d more (events.csv)", s->nev - k);
		} else if (s->ev_n_before && s->ev_n_after) {
			snprintf(buf[nl], sizeof buf[nl], "  %d: #ge = %.3g, N %d \xe2\x86\x92 %d", k + 1,
			         s->ev_eps[k], s->ev_n_before[k], s->ev_n_after[k]);
		} else {
			snprintf(buf[nl], sizeof buf[nl], "  %d: #ge = %.3g", k + 1, s->ev_eps[k]);
		}
		col[nl++] = 1;
	}
	for (int k = 0; k < nl; k++)
		text[k] = buf[k];
	legend_right(nl, text, col);
	return fig_end(&f, err);
}

int dc_plot_energy(const char *path, const struct dc_plot_series *s, char *err)
{
	struct fig f;
	struct axis x, y;
	/* each curve's colour, in order */
	static const int palette[] = { 3, 2, 4, 8, 9, 10, 11, 12 };
	enum { NPAL = sizeof palette / sizeof palette[0] };
	const int nc = s->nterm < DC_NTERMS ? (s->nterm > 0 ? s->nterm : 0) : DC_NTERMS;
	const double *const *curve = s->E;
	char name[DC_NTERMS][64];
	int colour[DC_NTERMS];
	for (int c = 0; c < nc; c++) {
		snprintf(name[c], sizeof name[c], "\xe2\x80\x94 %s", s->E_legend[c]);
		colour[c] = palette[c % NPAL];
	}
	int rc = fig_begin(&f, path, err);
	if (rc != DC_OK)
		return rc;
	if (setjmp(f.jump))
		return fig_fail(&f, err);
	fig_init(&f, 1150, 700);
	range(s->n, s->eps, &x.lo, &x.hi);
	/* log10 of the positive energies, at most six decades below the largest */
	double top = -INFINITY, bot = INFINITY;
	for (int c = 0; c < nc; c++)
		for (int i = 0; curve[c] && i < s->n; i++)
			if (curve[c][i] > 0 && isfinite(curve[c][i]))
				top = fmax(top, log10(curve[c][i]));
	for (int c = 0; c < nc; c++)
		for (int i = 0; curve[c] && i < s->n; i++)
			if (curve[c][i] > 0 && log10(curve[c][i]) > top - 6)
				bot = fmin(bot, log10(curve[c][i]));
	if (!(bot < top)) {
		bot = isfinite(top) ? top - 1 : -1;
		top = isfinite(top) ? top + 0.1 : 0;
	}
	y.lo = bot - 0.05 * (top - bot);
	y.hi = top + 0.05 * (top - bot);
	x.logscale = 0;
	y.logscale = 1;
	pladv(0);
	plschr(0, 1.1);
	plvpor(0.10, 0.70, 0.14, 0.88);
	frame(&x, &y, eps_axis(s), "energy [mJ]");
	plmtex("t", 3.0, 0.5, 0.5, "energy of the sheet (log scale)");
	plwidth(2);
	const char *text[DC_NTERMS + 1];
	int col[DC_NTERMS + 1], nl = 0;
	for (int c = 0; c < nc; c++) {
		if (!curve[c])
			continue;
		plcol0(colour[c]);
		line_finite(s->n, s->eps, curve[c], 1);
		text[nl] = name[c];
		col[nl++] = colour[c];
	}
	plwidth(1);
	for (int k = 0; k < s->nev; k++) {
		PLFLT ex[2] = { s->ev_eps[k], s->ev_eps[k] }, ey[2] = { y.lo, y.hi };
		plcol0(15);
		pllsty(2);
		plline(2, ex, ey);
		pllsty(1);
	}
	if (s->nev > 0) {
		text[nl] = "- - cone events";
		col[nl++] = 15;
	}
	legend_right(nl, text, col);
	return fig_end(&f, err);
}

/* ---- top views ------------------------------------------------------------------- */

/* The two colour maps of cmap1, piecewise linear in RGB: blue-white-red
 * (diverging) or a dark-blue to yellow ramp. */
struct cmap {
	int n;
	PLFLT pos[4], r[4], g[4], b[4];
};
static const struct cmap cmaps[2] = {
	{ 4, { 0, 0.35, 0.7, 1 }, { 0.15, 0.1, 0.55, 0.99 }, { 0.05, 0.45, 0.8, 0.9 },
	  { 0.45, 0.75, 0.35, 0.15 } },
	{ 3, { 0, 0.5, 1 }, { 0.1, 1, 0.8 }, { 0.2, 1, 0.1 }, { 0.8, 1, 0.1 } },
};

static void set_cmap(int diverging)
{
	const struct cmap *m = &cmaps[diverging != 0];
	plscmap1l(1, m->n, m->pos, m->r, m->g, m->b, NULL);
}

void dc_plot_cmap(int diverging)
{
	set_cmap(diverging);
}

void dc_plot_cmap_rgb(int diverging, double t, double rgb[3])
{
	const struct cmap *m = &cmaps[diverging != 0];
	t = isfinite(t) ? fmin(fmax(t, 0.0), 1.0) : 0.5;
	int k = 0;
	while (k + 2 < m->n && t > m->pos[k + 1])
		k++;
	double w = (t - m->pos[k]) / (m->pos[k + 1] - m->pos[k]);
	rgb[0] = m->r[k] + w * (m->r[k + 1] - m->r[k]);
	rgb[1] = m->g[k] + w * (m->g[k + 1] - m->g[k]);
	rgb[2] = m->b[k] + w * (m->b[k + 1] - m->b[k]);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* The colour range of panels k0..k1-1 pooled: full, or clipped at the
 * percentiles (linear between order statistics); symmetric about 0 if
 * diverging. */
static void pooled_range(const struct dc_plot_state *st, int k0, int k1,
                         const struct dc_plot_top_opts *o, double *lo, double *hi)
{
	size_t n = 0;
	for (int k = k0; k < k1; k++)
		n += (size_t)st[k].n;
	double *v = o->clip_pct > 0 ? malloc((n > 0 ? n : 1) * sizeof *v) : NULL;
	*lo = INFINITY;
	*hi = -INFINITY;
	size_t m = 0;
	for (int k = k0; k < k1; k++)
		for (int i = 0; i < st[k].n; i++) {
			double c = st[k].c[i];
			if (!isfinite(c))
				continue;
			*lo = fmin(*lo, c);
			*hi = fmax(*hi, c);
			if (v)
				v[m++] = c;
		}
	if (v && m > 1) {
		qsort(v, m, sizeof *v, cmp_double);
		double p = fmin(o->clip_pct, 50.0) / 100.0 * (double)(m - 1);
		size_t i = (size_t)p;
		double a = v[i] + (p - (double)i) * (v[i + 1 < m ? i + 1 : i] - v[i]);
		double q = (double)(m - 1) - p;
		size_t j = (size_t)q;
		double b = v[j] + (q - (double)j) * (v[j + 1 < m ? j + 1 : j] - v[j]);
		*lo = a;
		*hi = b;
	}
	free(v);
	if (o->diverging && isfinite(*lo)) {
		double a = fmax(fabs(*lo), fabs(*hi));
		*lo = -a;
		*hi = a;
	}
	if (!(*lo < *hi)) {
		double c = isfinite(*lo) ? *lo : 0.0, d = fabs(c) > 0 ? 0.05 * fabs(c) : 1.0;
		*lo = c - d;
		*hi = c + d;
	}
}

void dc_plot_top_range(const struct dc_plot_state *st, int nstate,
                       const struct dc_plot_top_opts *o, int k, double *lo, double *hi)
{
	if (k >= 0 && o->per_panel)
		pooled_range(st, k, k + 1, o, lo, hi);
	else
		pooled_range(st, 0, nstate, o, lo, hi);
}

/* A colour bar from lo to hi in the viewport x0..x1, y0..y1, its label on
 * its right and a note (may be NULL) in small type beyond. */
static void colour_bar(double x0, double x1, double y0, double y1, double lo, double hi,
                       const char *label, const char *note, double cs)
{
	plvpor(x0, x1, y0, y1);
	plwind(0, 1, lo, hi);
	for (int j = 0; j < 64; j++) {
		PLFLT bx[4] = { 0, 1, 1, 0 };
		PLFLT a = lo + (hi - lo) * j / 64.0, b = lo + (hi - lo) * (j + 1) / 64.0;
		PLFLT by[4] = { a, a, b, b };
		plcol0(1);
		plcol1((j + 0.5) / 64.0);
		plfill(4, bx, by);
	}
	plcol0(1);
	plbox("bc", 0, 0, "bc", 0, 0);
	struct axis ya = { lo, hi, 0 };
	double t[TICK_CAP];
	int n = axis_ticks(&ya, t);
	char s[48];
	for (int k = 0; k < n; k++) {
		tick_label(t[k], s, sizeof s);
		plmtex("rv", 0.5, (t[k] - lo) / (hi - lo), 0.0, s);
	}
	const double off = 1.6 + 0.75 * axis_label_width(&ya);   /* in characters of 0.9 */
	plmtex("r", off, 0.5, 0.5, label);
	if (note && note[0]) {
		plschr(0, 0.7 * cs);
		plmtex("r", (off + 2.0) * 0.9 / 0.7, 0.5, 0.5, note);
	}
}

/* The cones of a state: a dashed line from the centre to the ring along
 * each cone's centre, an arc of +-half-angle just outside the ring, and
 * the half-angle in degrees beyond it. */
static void mark_cones(const struct dc_plot_state *s, double R, double cs)
{
	plcol0(1);
	for (int c = 0; c < s->ncone; c++) {
		double a = s->cone_centre[c], h = s->cone_half[c];
		if (!isfinite(a) || !isfinite(h))
			continue;
		PLFLT lx[2] = { 0, R * cos(a) }, ly[2] = { 0, R * sin(a) };
		pllsty(2);
		plwidth(1.5);
		plline(2, lx, ly);
		pllsty(1);
		enum { NA = 48 };
		PLFLT ax[NA], ay[NA];
		for (int j = 0; j < NA; j++) {
			double t = a - h + 2 * h * j / (NA - 1.0);
			ax[j] = 1.05 * R * cos(t);
			ay[j] = 1.05 * R * sin(t);
		}
		plwidth(3);
		plline(NA, ax, ay);
		plwidth(1);
		char txt[32];
		snprintf(txt, sizeof txt, "%.0f\xc2\xb0", h * 180.0 / M_PI);
		plschr(0, 0.8 * cs);
		plptex(1.3 * R * cos(a), 1.3 * R * sin(a), 1, 0, 0.5, txt);
	}
}

/* The panel's two-line title "what: details". */
static void panel_title(const char *label, double cs)
{
	char head[160];
	snprintf(head, sizeof head, "%s", label);
	char *colon = strstr(head, ": ");
	plschr(0, 0.85 * cs);
	if (colon) {
		*colon = '\0';
		plmtex("t", 2.6, 0.5, 0.5, head);
		plmtex("t", 1.0, 0.5, 0.5, colon + 2);
	} else {
		plmtex("t", 1.0, 0.5, 0.5, head);
	}
}

int dc_plot_top(const char *path, const struct dc_plot_state *st, int nstate,
                const struct dc_plot_top_opts *o, char *err)
{
	struct fig f;
	if (nstate < 1) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: no state to show", path);
		return DC_EINVAL;
	}
	int rc = fig_begin(&f, path, err);
	if (rc != DC_OK)
		return rc;
	if (setjmp(f.jump))
		return fig_fail(&f, err);
	/* panels of 560 px, 110 px on the left for the y axis, a bar of 190 px
	 * after each panel (per_panel) or after the last */
	const int pw = 580, left = 100, bar = 230, gap = o->per_panel ? 90 : 0;   /* gap: room
	                                                  for the next panel's y ticks */
	const int W = left + nstate * pw + (o->per_panel ? nstate : 1) * bar + (nstate - 1) * gap,
	          H = 700;
	fig_init(&f, W, H);
	/* PLplot's characters grow with the page's width: the text of the
	 * per-panel layout as large as the shared one's */
	const double cs = (double)(left + nstate * pw + bar) / W;
	set_cmap(o->diverging);
	pladv(0);
	char note[200] = "";
	if (o->clip_pct > 0)
		snprintf(note, sizeof note, "clipped at the %g and %g percentiles", o->clip_pct,
		         100.0 - o->clip_pct);
	double R = o->ring_R;
	for (int k = 0; k < nstate; k++)
		for (int i = 0; i < st[k].n; i++)
			R = fmax(R, hypot(st[k].x[3 * i], st[k].x[3 * i + 1]));
	R *= 1.08;
	for (int k = 0; k < nstate; k++) {
		const struct dc_plot_state *s = &st[k];
		double lo, hi;
		dc_plot_top_range(st, nstate, o, k, &lo, &hi);
		double x0 = left + k * (pw + (o->per_panel ? bar + gap : 0));
		plschr(0, 0.9 * cs);
		plvpas((x0 + 30) / W, (x0 + pw - 40) / W, 0.15, 0.85, 1.0);
		struct axis xa = { -R, R, 0 }, ya = { -R, R, 0 };
		frame(&xa, &ya, "x [mm]", k == 0 ? "y [mm]" : "");
		panel_title(s->label, cs);
		plssym(0, 0.5);
		for (int i = 0; i < s->n; i++) {
			double v = s->c[i];
			if (!isfinite(v))
				continue;
			PLFLT px = s->x[3 * i], py = s->x[3 * i + 1];
			double t = (v - lo) / (hi - lo);
			plcol1(t < 0 ? 0 : t > 1 ? 1 : t);
			plpoin(1, &px, &py, 17);
		}
		plcol0(1);
		plwidth(1.5);
		plarc(0, 0, o->ring_R, o->ring_R, 0, 360, 0, 0);
		plwidth(1);
		mark_cones(s, o->ring_R, cs);
		if (o->per_panel || k == nstate - 1) {
			double b0 = x0 + pw + 5;
			plschr(0, 0.9 * cs);
			colour_bar(b0 / W, (b0 + 22) / W, 0.14, 0.84, lo, hi, o->what, note, cs);
		}
	}
	return fig_end(&f, err);
}

int dc_plot_profiles(const char *path, const struct dc_plot_state *st, int nstate,
                     char *err)
{
	struct fig f;
	if (nstate < 1) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: no state to show", path);
		return DC_EINVAL;
	}
	int rc = fig_begin(&f, path, err);
	if (rc != DC_OK)
		return rc;
	if (setjmp(f.jump))
		return fig_fail(&f, err);
	const int ph = 270, top = 100, bottom = 30, H = top + nstate * ph + bottom;
	fig_init(&f, 1000, H);
	static const int colour[] = { 3, 4, 2, 1 };
	pladv(0);
	for (int k = 0; k < nstate; k++) {
		struct axis xa = { -M_PI, M_PI, 0 }, ya;
		range(st[k].nphi, st[k].z, &ya.lo, &ya.hi);
		double m = 0.08 * (ya.hi - ya.lo);
		ya.lo -= m;
		ya.hi += m;
		ya.logscale = 0;
		double y1 = 1.0 - (double)(top + k * ph) / H, y0 = y1 - (ph - 85.0) / H;
		plschr(0, 1.0);
		plvpor(0.11, 0.97, y0, y1);
		frame(&xa, &ya, k == nstate - 1 ? "reference angle #gf [rad]" : "", "z [mm]");
		plschr(0, 0.95);
		plmtex("t", 1.0, 0.0, 0.0, st[k].label);
		plcol0(colour[k % 4]);
		plwidth(2);
		line_finite(st[k].nphi, st[k].phi, st[k].z, 0);
		plwidth(1);
		plcol0(1);
	}
	plvpor(0.11, 0.97, 0, 1);
	plschr(0, 1.0);
	plmtex("t", -2.0, 0.5, 0.5, "circumferential profiles z(#gf) at r = 2R#dp#u/3 (own z range per panel)");
	return fig_end(&f, err);
}

/* A fit's page: its axes with their labels and its title. */
static void fit_page(struct fig *fg, const struct axis *xa, const struct axis *ya,
                     const struct dc_plot_fit *f)
{
	fig_init(fg, 900, 760);
	pladv(0);
	plschr(0, 1.1);
	plvpor(0.14, 0.95, 0.24, 0.90);
	frame(xa, ya, f->xlabel, f->ylabel);
	plschr(0, 1.0);
	plmtex("t", 1.5, 0.5, 0.5, f->title);
}

/* dc_plot_fit's straight line: linear axes from x = 0, the intercept and
 * its interval at x = 0. */
static int plot_fit_linear(const char *path, const struct dc_plot_fit *f, char *err)
{
	struct fig fg;
	double x1 = -INFINITY, y0 = f->intercept, y1 = f->intercept;
	for (int i = 0; i < f->n; i++) {
		x1 = fmax(x1, f->x[i]);
		y0 = fmin(y0, f->y[i]);
		y1 = fmax(y1, f->y[i]);
	}
	if (isfinite(f->intercept_lo)) {
		y0 = fmin(y0, f->intercept_lo);
		y1 = fmax(y1, f->intercept_hi);
	}
	double x0 = 0;
	for (int i = 0; i < f->n; i++)
		x0 = fmin(x0, f->x[i]);
	double mx = 0.06 * (x1 - x0 > 0 ? x1 - x0 : 1), my = 0.08 * (y1 - y0 > 0 ? y1 - y0 : 1);
	struct axis xa = { x0 - mx, x1 + mx, 0 }, ya = { y0 - my, y1 + my, 0 };
	PLFLT *lx = malloc(2 * (size_t)f->n * sizeof *lx);
	if (!lx) {
		snprintf(err, DC_ERRLEN, "out of memory drawing %.300s", path);
		return DC_ENOMEM;
	}
	for (int i = 0; i < f->n; i++) {
		lx[i] = f->x[i];
		lx[f->n + i] = f->y[i];
	}
	int rc = fig_begin(&fg, path, err);
	if (rc != DC_OK) {
		free(lx);
		return rc;
	}
	if (setjmp(fg.jump)) {
		free(lx);
		return fig_fail(&fg, err);
	}
	fit_page(&fg, &xa, &ya, f);
	PLFLT fx[2] = { 0, xa.hi }, fy[2] = { f->intercept, f->intercept + f->slope * xa.hi };
	plcol0(2);
	plwidth(2);
	plline(2, fx, fy);
	plwidth(1);
	char text[3][160];
	snprintf(text[0], sizeof text[0], "\xe2\x97\x8f points (n = %d)", f->n);
	snprintf(text[1], sizeof text[1], "\xe2\x80\x94 fit: y = %.4g %+.4g x", f->intercept, f->slope);
	if (isfinite(f->intercept_lo)) {
		PLFLT bx[2] = { 0, 0 }, by[2] = { f->intercept_lo, f->intercept_hi };
		plline(2, bx, by);
		snprintf(text[2], sizeof text[2], "\xc3\x97 at x = 0: %.4g \xc2\xb1 %.2g (%.0f %% CI; slope "
		         "%.3g \xc2\xb1 %.2g)", f->intercept, 0.5 * (f->intercept_hi - f->intercept_lo),
		         100 * f->conf, f->slope, 0.5 * (f->slope_hi - f->slope_lo));
	} else {
		snprintf(text[2], sizeof text[2], "\xc3\x97 at x = 0: %.4g (no CI from 2 points)",
		         f->intercept);
	}
	PLFLT px = 0, py = f->intercept;
	plssym(0, 2.0);
	plpoin(1, &px, &py, 5);
	plcol0(3);
	plssym(0, 1.6);
	plpoin(f->n, lx, lx + f->n, 17);
	plschr(0, 1.0);
	plcol0(3);
	plmtex("b", 5.2, 0.0, 0.0, text[0]);
	plcol0(2);
	plmtex("b", 6.7, 0.0, 0.0, text[1]);
	plmtex("b", 8.2, 0.0, 0.0, text[2]);
	plcol0(1);
	free(lx);
	return fig_end(&fg, err);
}

int dc_plot_fit(const char *path, const struct dc_plot_fit *f, char *err)
{
	struct fig fg;
	if (f->n < 1) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: no point to show", path);
		return DC_EINVAL;
	}
	if (f->linear)
		return plot_fit_linear(path, f, err);
	PLFLT *lx = malloc((size_t)f->n * sizeof *lx), *ly = malloc((size_t)f->n * sizeof *ly);
	if (!lx || !ly) {
		free(lx);
		free(ly);
		snprintf(err, DC_ERRLEN, "out of memory drawing %.300s", path);
		return DC_ENOMEM;
	}
	double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY, cx = 0, cy = 0;
	for (int i = 0; i < f->n; i++) {
		lx[i] = log10(f->x[i]);
		ly[i] = log10(f->y[i]);
		x0 = fmin(x0, lx[i]);
		x1 = fmax(x1, lx[i]);
		y0 = fmin(y0, ly[i]);
		y1 = fmax(y1, ly[i]);
		cx += lx[i] / f->n;
		cy += ly[i] / f->n;
	}
	/* a margin of a twentieth of a decade at least, so the points are inside */
	double mx = fmax(0.08 * (x1 - x0), 0.05), my = fmax(0.08 * (y1 - y0), 0.05);
	struct axis xa = { x0 - mx, x1 + mx, 1 }, ya = { y0 - my, y1 + my, 1 };
	int rc = fig_begin(&fg, path, err);
	if (rc != DC_OK) {
		free(lx);
		free(ly);
		return rc;
	}
	if (setjmp(fg.jump)) {
		free(lx);
		free(ly);
		return fig_fail(&fg, err);
	}
	fit_page(&fg, &xa, &ya, f);
	/* the fit: log10 y = log10(e) intercept + slope log10 x */
	PLFLT fx[2] = { xa.lo, xa.hi };
	PLFLT fy[2] = { f->intercept / log(10.0) + f->slope * xa.lo,
	                f->intercept / log(10.0) + f->slope * xa.hi };
	plcol0(2);
	plwidth(2);
	plline(2, fx, fy);
	char text[3][160];
	snprintf(text[0], sizeof text[0], "\xe2\x97\x8f points (n = %d)", f->n);
	if (isfinite(f->slope_lo))
		snprintf(text[1], sizeof text[1], "\xe2\x80\x94 fit: slope %.3g \xc2\xb1 %.2g (%.0f %% CI)",
		         f->slope, 0.5 * (f->slope_hi - f->slope_lo), 100 * f->conf);
	else
		snprintf(text[1], sizeof text[1], "\xe2\x80\x94 fit: slope %.3g (no CI from 2 points)",
		         f->slope);
	if (isfinite(f->expected)) {
		PLFLT ex[2] = { xa.lo, xa.hi };
		PLFLT ey[2] = { cy + f->expected * (xa.lo - cx), cy + f->expected * (xa.hi - cx) };
		plcol0(15);
		pllsty(2);
		plwidth(1);
		plline(2, ex, ey);
		pllsty(1);
		snprintf(text[2], sizeof text[2], "- - expected slope %g", f->expected);
	}
	plcol0(3);
	plssym(0, 1.6);
	plpoin(f->n, lx, ly, 17);
	/* the legend, below the axes */
	plschr(0, 1.0);
	plcol0(3);
	plmtex("b", 5.2, 0.0, 0.0, text[0]);
	plcol0(2);
	plmtex("b", 6.7, 0.0, 0.0, text[1]);
	if (isfinite(f->expected)) {
		plcol0(15);
		plmtex("b", 8.2, 0.0, 0.0, text[2]);
	}
	plcol0(1);
	free(lx);
	free(ly);
	return fig_end(&fg, err);
}

/* ---- convergence in the lattice spacing ------------------------------------------ */

int dc_plot_converge(const char *path, const struct dc_plot_conv *c, int nc, char *err)
{
	struct fig fg;
	enum { NCURVE = 60 };
	if (nc < 1) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: no observable to show", path);
		return DC_EINVAL;
	}
	int rc = fig_begin(&fg, path, err);
	if (rc != DC_OK)
		return rc;
	if (setjmp(fg.jump))
		return fig_fail(&fg, err);
	const int ncol = nc < 3 ? nc : 3, nrow = (nc + ncol - 1) / ncol;
	const int pw = 540, ph = 430, top = 50, W = ncol * pw, H = top + nrow * ph;
	fig_init(&fg, W, H);
	pladv(0);
	for (int j = 0; j < nc; j++) {
		const struct dc_plot_conv *o = &c[j];
		int has = isfinite(o->f0) && isfinite(o->p) && o->p > 0 && isfinite(o->q_fine);
		double qmax = 0, lo, hi;
		for (int k = 0; k < o->n; k++)
			qmax = fmax(qmax, o->q0[k]);
		range(o->n, o->value, &lo, &hi);
		if (isfinite(o->f0)) {
			double u = isfinite(o->u) ? o->u : 0;
			lo = fmin(lo, o->f0 - u);
			hi = fmax(hi, o->f0 + u);
		}
		double m = 0.1 * (hi - lo);
		qmax = qmax > 0 ? qmax : 1;
		struct axis xa = { -0.04 * qmax, 1.08 * qmax, 0 }, ya = { lo - m, hi + m, 0 };
		int col = j % ncol, row = j / ncol;
		double x0 = (col * pw + 100.0) / W, x1 = ((col + 1) * pw - 30.0) / W;
		double y1 = 1.0 - (top + row * ph + 60.0) / H, y0 = 1.0 - (top + (row + 1) * ph - 80.0) / H;
		plschr(0, 0.75);
		plvpor(x0, x1, y0, y1);
		frame(&xa, &ya, "q#d0#u [mm]", o->name);
		char title[160];
		if (isfinite(o->f0))
			snprintf(title, sizeof title, "f#d0#u = %.4g \xc2\xb1 %.2g, p = %.3g", o->f0, o->u,
			         o->p);
		else
			snprintf(title, sizeof title, "no extrapolation (%.100s)", o->flags ? o->flags : "");
		plmtex("t", 2.6, 0.0, 0.0, o->name);
		plmtex("t", 1.0, 0.0, 0.0, title);
		if (has) {  /* f0 + (f_fine - f0) (q/q_fine)^p through the finest level */
			PLFLT cx[NCURVE + 1], cy[NCURVE + 1];
			for (int i = 0; i <= NCURVE; i++) {
				cx[i] = xa.hi * i / NCURVE;   /* from q0 = 0 */
				cy[i] = o->f0 + (o->f_fine - o->f0) * pow(cx[i] / o->q_fine, o->p);
				cy[i] = fmin(fmax(cy[i], ya.lo), ya.hi);
			}
			plcol0(2);
			plwidth(2);
			plline(NCURVE + 1, cx, cy);
			plwidth(1);
		}
		if (isfinite(o->f0)) {  /* the extrapolation at q0 = 0, with its quoted band */
			PLFLT ex = 0, ey = o->f0, elo = o->f0 - (isfinite(o->u) ? o->u : 0),
			      ehi = o->f0 + (isfinite(o->u) ? o->u : 0);
			plcol0(2);
			plerry(1, &ex, &elo, &ehi);
			plssym(0, 1.4);
			plpoin(1, &ex, &ey, 4);
		}
		plcol0(3);
		plssym(0, 1.4);
		for (int k = 0; k < o->n; k++)
			if (isfinite(o->value[k])) {
				PLFLT px = o->q0[k], py = o->value[k];
				plpoin(1, &px, &py, 17);
			}
		plcol0(1);
	}
	plvpor(0, 1, 0, 1);
	plschr(0, 0.8);
	plmtex("t", -1.6, 0.5, 0.5, "convergence in the lattice spacing: the levels (dots), "
	       "f#d0#u + C q#d0#u#up#d (line), f#d0#u with its uncertainty at q#d0#u = 0");
	return fig_end(&fg, err);
}
