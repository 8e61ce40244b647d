/* Figures (src/plot/plot.c, PLplot) and their matplotlib scripts (src/plot/figscript.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_PLOT_PLOT_H
#define DCONE_PLOT_PLOT_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "dcone/plot.h"
#include "dcone/terms.h"

/*
 * Each function writes one figure atomically, as PNG, PDF or SVG by the
 * extension of its path (.png, .pdf, .svg; anything else: PNG).  PLplot
 * prints nothing and its fatal errors come back as DC_EIO with the message,
 * not as an exit.  Every axis has its own tick labels (a log axis at the
 * decades, and at 2 and 5 or at every digit, or on a linear grid of nice
 * values, when it spans few decades); labels give units. */
/* The tick values of an axis from lo to hi (values, lo < hi, > 0 if
 * logscale), at most cap of them; returns their count. */
int dc_plot_axis_ticks(double lo, double hi, int logscale, double *t, int cap);
enum dc_plot_format { DC_PLOT_PNG, DC_PLOT_PDF, DC_PLOT_SVG, DC_PLOT_NFORMAT };
/* "png", "pdf", "svg". */
const char *dc_plot_format_name(enum dc_plot_format f);
/* The format named by name ("png", "pdf", "svg"); -1 for any other. */
int dc_plot_format_parse(const char *name);
/* The format of a path by its extension (PNG unless .pdf or .svg). */
enum dc_plot_format dc_plot_format_of(const char *path);

struct dc_plot_series {
	int n;
	const double *eps, *force;                        /* n each; may hold NAN */
	int nterm;                                        /* energy curves (at most DC_NTERMS) */
	const double *E[DC_NTERMS];                       /* n each, or NULL: no curve */
	const char *E_legend[DC_NTERMS];                  /* each curve's legend */
	int nev;
	const double *ev_eps, *ev_force;                  /* nev: the events (eps, force after) */
	const int *ev_n_before, *ev_n_after;              /* nev: cones before and after, or NULL */
	double F_c, eps_c;                                /* the critical force [N] at eps_c,
	                                                     NAN: no cone */
	const char *load_on;                              /* what the force acts on: "clamp";
	                                                     NULL: "clamp" */
	int eps_of_R_r;                                   /* 1: eps = d/R_r (R_c = 0), 0: the
	                                                     axis says d/(R_r - R_c) */
};
/* force.png: F against eps, F_c marked and labelled, each event a numbered
 * dashed line, explained in a legend beside the axes. */
int dc_plot_force(const char *path, const struct dc_plot_series *s, char *err);
/* energy.png: stretching, bending and contact energy on a log axis. */
int dc_plot_energy(const char *path, const struct dc_plot_series *s, char *err);

/* A state of the sheet for a top view: particles at (x, y), coloured by c. */
struct dc_plot_state {
	const char *label;        /* "wrinkles, step 12, eps = 0.06" */
	int n;
	const double *x;          /* 3n */
	const double *c;          /* n */
	int nphi;
	const double *phi, *z;    /* circumferential profile */
	int ncone;
	const double *cone_centre, *cone_half;   /* ncone: the major cones' centres and
	                                            half-angles about the ring axis [rad] */
};
/* How a top view colours its panels. */
struct dc_plot_top_opts {
	double ring_R;            /* the ring's circle drawn on each panel [mm] */
	const char *what;         /* the colour bar's quantity with its unit: "z [mm]" */
	int diverging;            /* a blue-white-red scale symmetric about 0 (stress),
	                             else a sequential one (height) */
	int per_panel;            /* 1: each panel its own colour range and bar;
	                             0: one range and one bar for all panels */
	double clip_pct;          /* > 0: the range ends at the clip_pct and 100 - clip_pct
	                             percentiles (said on the bar), values beyond take
	                             the end colours; 0: the full range */
};
/* nstate panels side by side, the cones of each state marked: a line
 * from the centre to the ring along the cone's centre and an arc of the
 * half-angle either side of it, outside the ring. */
int dc_plot_top(const char *path, const struct dc_plot_state *st, int nstate,
                const struct dc_plot_top_opts *o, char *err);
/* The colour range dc_plot_top gives panel k (k < 0: the shared one). */
void dc_plot_top_range(const struct dc_plot_state *st, int nstate,
                       const struct dc_plot_top_opts *o, int k, double *lo, double *hi);
/* The circumferential profiles, one panel per state (own z range each). */
int dc_plot_profiles(const char *path, const struct dc_plot_state *st, int nstate,
                     char *err);

/* A log-log fit in the style of the paper's Figs. 5-6: the n points (x, y
 * > 0), the fitted line y = e^intercept x^slope, the slope with its
 * confidence interval in the legend (below the axes), and (expected
 * finite) the expected slope as a dashed line through the points' centre
 * (in logs).  linear: the straight line y = intercept + slope x on linear
 * axes that reach x = 0, the intercept (the extrapolation) marked there
 * with its interval. */
struct dc_plot_fit {
	const char *title, *xlabel, *ylabel;   /* labels with units */
	int n;
	const double *x, *y;
	double slope, intercept;      /* of ln y = intercept + slope ln x (linear: of y, x) */
	double slope_lo, slope_hi;    /* NAN: no interval (two points) */
	double conf;                  /* e.g. 0.95 */
	double expected;              /* NAN: none */
	int linear;                   /* 1: y = intercept + slope x on linear axes from x = 0,
	                                 the intercept's interval drawn there */
	double intercept_lo, intercept_hi;   /* linear: NAN: no interval */
};
int dc_plot_fit(const char *path, const struct dc_plot_fit *f, char *err);

/* Convergence in the lattice spacing (dcone converge): one panel per
 * observable, its levels' values against q0 (NAN: not shown), the
 * extrapolation f0 + (f_fine - f0)(q0/q_fine)^p through the finest level
 * used (when f0 and p > 0 are finite), and f0 -+ u at q0 = 0. */
struct dc_plot_conv {
	const char *name;             /* the observable, as in converge.csv */
	int n;
	const double *q0, *value;     /* n: the levels [mm] and their values */
	double f0, p, u;              /* the extrapolated value, the order, the quoted uncertainty */
	double q_fine, f_fine;        /* the finest level used */
	const char *flags;            /* what the estimate flagged ("" or NULL: nothing) */
};
int dc_plot_converge(const char *path, const struct dc_plot_conv *c, int n, char *err);

/* A page of w x h pixels drawn by draw(ctx) with PLplot calls (PLplot's
 * stream is set up, cmap0 as for the figures above; draw must not
 * allocate: a PLplot error jumps out of it and comes back as DC_EIO).
 * dc_plot_png leaves the PNG in *png (malloc'd, free()), *len bytes; what
 * names it in messages.  dc_plot_draw writes it to path atomically. */
typedef void (*dc_plot_draw_fn)(void *ctx);
int dc_plot_png(const char *what, int w, int h, dc_plot_draw_fn draw, void *ctx,
                unsigned char **png, size_t *len, char *err);
int dc_plot_draw(const char *path, int w, int h, dc_plot_draw_fn draw, void *ctx, char *err);
/* The figures' colour maps (diverging: blue-white-red, else dark blue to
 * yellow): dc_plot_cmap makes one PLplot's cmap1 (inside draw);
 * dc_plot_cmap_rgb gives its colour at t in [0, 1] (clamped; NAN: 0.5). */
void dc_plot_cmap(int diverging);
void dc_plot_cmap_rgb(int diverging, double t, double rgb[3]);

/* The script that redraws a figure with matplotlib (src/plot/figscript.c),
 * written atomically to path and made executable: kind "force", "energy",
 * "top", "profiles" or "fit" (src/plot/figscripts/KIND.py), config the
 * figure's parameters (a JSON object the script reads as CONFIG: name,
 * format, dir, ...; docs/output.md). */
struct cJSON;
int dc_figscript_write(const char *path, const char *kind, const struct cJSON *config,
                       char *err);

#endif /* DCONE_PLOT_PLOT_H */
