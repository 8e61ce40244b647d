/* The 3-D view of the sheet (plot/plot3d.h).
 *
 * PLplot's own 3-D API (plw3d, plot3d, plsurf3d) draws surfaces given on a
 * rectangular grid z(x, y); the sheet is a triangulated surface that folds
 * over itself where it wraps the ring, which no z(x, y) holds.  So the
 * projection is done here: every polygon (the lattice triangles, the
 * torus's and the clamp's facets) is projected in perspective, the
 * polygons are sorted by the depth of their centroids and filled far to
 * near with plfill (the painter's algorithm: the facets are small beside
 * the sheet's curvature, so an order by centroid hides what is behind).
 * Each facet's colour is its field's colour on the scale times a Lambert
 * term |n . l| of its normal n against a light l above and left of the
 * camera, plus an ambient part, so the folds read as shape. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot/plplot.h>

#include "plot/plot.h"
#include "plot/plot3d.h"

/* The tessellation of the ring (around the axis, around the tube) and of
 * the clamp's rim; the clamp's height above the sheet drawn, in units of
 * its radius. */
enum { RING_NU = 160, RING_NV = 10, CLAMP_NSEG = 72 };
/* Points on each of the two circles whose projection sets a view's window. */
enum { WINDOW_NSEG = 90 };
static const double clamp_height = 0.08;
/* The pinned circle's tube radius drawn, in lattice spacings (its particles
 * lie within q0/2 of the circle). */
static const double pin_tube = 0.35;
/* Colours of the ring and the clamp (RGB in [0, 1]); ambient and diffuse
 * parts of the shading. */
static const double ring_rgb[3] = { 0.78, 0.78, 0.80 }, clamp_rgb[3] = { 0.30, 0.30, 0.34 };
static const double ambient = 0.32, diffuse = 0.68;
/* cmap0 entry each facet's colour is set into (plot.c uses 0-4 and 15). */
enum { FILL_COLOUR = 14 };
/* The share of a panel's width that the view takes; the colour bar and its
 * labels are in the rest. */
static const double view_share = 0.82;

int dc_scene_init(struct dc_scene *sc, const struct dc_support *sup, const struct dc_ring *r,
                  double lip, char *err)
{
	const struct dc_sheet *s = sup->sheet;
	const unsigned char *fx = sup->fixed;
	int *all = NULL, nall = 0;
	memset(sc, 0, sizeof *sc);
	int rc = dc_sheet_triangles(s, &all, &nall, err);
	if (rc != DC_OK)
		return rc;
	sc->shape = sup->ops->shape;
	int k = 0;
	for (int t = 0; t < nall; t++) {
		const int *v = all + 3 * t;
		if (sc->shape == DC_SUPPORT_SHAPE_DISK && fx[v[0]] && fx[v[1]] && fx[v[2]])
			continue;
		memmove(all + 3 * k, v, 3 * sizeof *v);
		k++;
	}
	sc->n = s->n;
	sc->tri = all;
	sc->ntri = k;
	sc->fixed = fx;
	sc->R_t = r->R_t;
	sc->z_t = r->z_t;
	sc->lip = lip > 0 ? lip : 0.5 * s->p.q0;
	sc->R_support = s->p.R_c > 0 ? s->p.R_c : s->p.q0;
	sc->tube = pin_tube * s->p.q0;
	return DC_OK;
}

void dc_scene_free(struct dc_scene *sc)
{
	free(sc->tri);
	memset(sc, 0, sizeof *sc);
}

void dc_scene_box_init(const struct dc_scene *sc, double box[6])
{
	const double R = sc->R_t + sc->lip;
	box[0] = box[2] = -R;
	box[1] = box[3] = R;
	box[4] = sc->z_t - sc->lip;
	box[5] = sc->z_t + sc->lip;
}

void dc_scene_box_grow(const struct dc_scene *sc, const double *x, double box[6])
{
	for (int i = 0; i < sc->n; i++)
		for (int c = 0; c < 3; c++) {
			double v = x[3 * i + c];
			if (!isfinite(v))
				continue;
			box[2 * c] = fmin(box[2 * c], v);
			box[2 * c + 1] = fmax(box[2 * c + 1], v);
		}
}

void dc_scale_start(struct dc_scale *s, int diverging, const char *label)
{
	s->lo = INFINITY;
	s->hi = -INFINITY;
	s->diverging = diverging;
	s->label = label;
	s->note = NULL;
}

void dc_scale_grow(struct dc_scale *s, int n, const double *v, int stride)
{
	for (int i = 0; i < n; i++) {
		double a = v[(size_t)i * (size_t)stride];
		if (isfinite(a)) {
			s->lo = fmin(s->lo, a);
			s->hi = fmax(s->hi, a);
		}
	}
}

void dc_scale_finish(struct dc_scale *s)
{
	if (!(s->lo <= s->hi)) {
		s->lo = 0;
		s->hi = 1;
	}
	if (s->diverging) {
		s->hi = fmax(fabs(s->lo), fabs(s->hi));
		s->lo = -s->hi;
	}
	if (!(s->hi - s->lo > 1e-12 * fmax(fabs(s->lo), fabs(s->hi)))) {
		double m = s->hi != 0 ? 0.05 * fabs(s->hi) : 1.0;
		s->lo -= m;
		s->hi += m;
	}
}

/* ---- projection ------------------------------------------------------------ */

static void sub3(const double a[3], const double b[3], double out[3])
{
	for (int c = 0; c < 3; c++)
		out[c] = a[c] - b[c];
}

static double dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
	out[0] = a[1] * b[2] - a[2] * b[1];
	out[1] = a[2] * b[0] - a[0] * b[2];
	out[2] = a[0] * b[1] - a[1] * b[0];
}

static void unit3(double a[3])
{
	double n = sqrt(dot3(a, a));
	if (n > 0)
		for (int c = 0; c < 3; c++)
			a[c] /= n;
}

/* The camera's frame: its position, its right, up and forward axes, and
 * the direction towards the light. */
struct frame {
	double eye[3], right[3], up[3], fwd[3], light[3];
};

static void camera_frame(const struct dc_camera *cam, const double box[6], struct frame *f)
{
	const double deg = M_PI / 180.0;
	double az = cam->azim * deg, el = cam->elev * deg;
	double centre[3], half[3];
	for (int c = 0; c < 3; c++) {
		centre[c] = 0.5 * (box[2 * c] + box[2 * c + 1]);
		half[c] = 0.5 * (box[2 * c + 1] - box[2 * c]);
	}
	double R = sqrt(dot3(half, half)), D = cam->dist * (R > 0 ? R : 1.0);
	double u[3] = { cos(el) * cos(az), cos(el) * sin(az), sin(el) };
	for (int c = 0; c < 3; c++) {
		f->eye[c] = centre[c] + D * u[c];
		f->fwd[c] = -u[c];
	}
	/* fwd x z, normalised: the same for every elevation, straight down too */
	f->right[0] = -sin(az);
	f->right[1] = cos(az);
	f->right[2] = 0.0;
	cross3(f->right, f->fwd, f->up);
	for (int c = 0; c < 3; c++)
		f->light[c] = -0.30 * f->right[c] + 0.45 * f->up[c] - 0.85 * f->fwd[c];
	unit3(f->light);
}

/* Screen coordinates of p (perspective divide by its depth); its depth. */
static double project(const struct frame *f, const double p[3], double *sx, double *sy)
{
	double v[3];
	sub3(p, f->eye, v);
	double depth = dot3(v, f->fwd);
	double d = depth > 1e-9 ? depth : 1e-9;
	*sx = dot3(v, f->right) / d;
	*sy = dot3(v, f->up) / d;
	return depth;
}

/* ---- building a view --------------------------------------------------------- */

struct builder {
	struct dc_view *v;
	const struct frame *f;
	double *depth;
};

/* Adds the polygon p[nv][3] with base colour rgb, shaded. */
static void add_poly(struct builder *b, int nv, const double (*p)[3], const double rgb[3])
{
	struct dc_view *v = b->v;
	const int k = v->npoly++;
	double e1[3], e2[3], n[3], cen[3] = { 0, 0, 0 }, toward[3];
	sub3(p[1], p[0], e1);
	sub3(p[nv - 1], p[0], e2);
	cross3(e1, e2, n);
	unit3(n);
	for (int j = 0; j < nv; j++)
		for (int c = 0; c < 3; c++)
			cen[c] += p[j][c] / nv;
	sub3(b->f->eye, cen, toward);
	if (dot3(n, toward) < 0)
		for (int c = 0; c < 3; c++)
			n[c] = -n[c];
	double lambert = dot3(n, b->f->light);
	double shade = ambient + diffuse * (lambert > 0 ? lambert : 0.0);
	for (int c = 0; c < 3; c++) {
		double val = rgb[c] * shade;
		v->rgb[3 * k + c] = (unsigned char)lround(255.0 * (val < 1 ? val : 1.0));
	}
	v->nv[k] = (unsigned char)nv;
	for (int j = 0; j < nv; j++)
		project(b->f, p[j], &v->px[4 * k + j], &v->py[4 * k + j]);
	double sx, sy;
	b->depth[k] = project(b->f, cen, &sx, &sy);
}

/* A torus about the vertical axis through (cx, cy): centre-line radius R
 * at height z, tube radius tube. */
static void add_torus(struct builder *b, double cx, double cy, double z, double R, double tube,
                      const double rgb[3])
{
	for (int i = 0; i < RING_NU; i++)
		for (int j = 0; j < RING_NV; j++) {
			double p[4][3];
			for (int c = 0; c < 4; c++) {
				double a = 2.0 * M_PI * (i + (c == 1 || c == 2)) / RING_NU;
				double t = 2.0 * M_PI * (j + (c >= 2)) / RING_NV;
				double rho = R + tube * cos(t);
				p[c][0] = cx + rho * cos(a);
				p[c][1] = cy + rho * sin(a);
				p[c][2] = z + tube * sin(t);
			}
			add_poly(b, 4, (const double (*)[3])p, rgb);
		}
}

/* The support's particles' centroid (finite positions only) into cen;
 * 0 if there is none. */
static int support_centroid(const struct dc_scene *sc, const double *x, double cen[3])
{
	int m = 0;
	cen[0] = cen[1] = cen[2] = 0;
	for (int i = 0; i < sc->n; i++)
		if (sc->fixed[i] && isfinite(x[3 * i]) && isfinite(x[3 * i + 1]) &&
		    isfinite(x[3 * i + 2])) {
			for (int c = 0; c < 3; c++)
				cen[c] += x[3 * i + c];
			m++;
		}
	for (int c = 0; m > 0 && c < 3; c++)
		cen[c] /= m;
	return m > 0;
}

/* The support.  The clamp: a disk of radius R_support about the clamped
 * particles' centroid, clamp_height R_support above their mean height,
 * and its rim down to that height (the half below the sheet is hidden by
 * it).  The pin: a thin torus along the pinned circle at the pinned
 * particles' mean height. */
static void add_support(struct builder *b, const struct dc_scene *sc, const double *x)
{
	double cen[3];
	if (sc->shape == DC_SUPPORT_SHAPE_NONE || !support_centroid(sc, x, cen))
		return;
	if (sc->shape == DC_SUPPORT_SHAPE_CIRCLE) {
		add_torus(b, cen[0], cen[1], cen[2], sc->R_support, sc->tube, clamp_rgb);
		return;
	}
	const double R = sc->R_support, top = cen[2] + clamp_height * R;
	for (int s = 0; s < CLAMP_NSEG; s++) {
		double c0 = cos(2.0 * M_PI * s / CLAMP_NSEG), s0 = sin(2.0 * M_PI * s / CLAMP_NSEG);
		double c1 = cos(2.0 * M_PI * (s + 1) / CLAMP_NSEG);
		double s1 = sin(2.0 * M_PI * (s + 1) / CLAMP_NSEG);
		double w[3][3] = { { cen[0], cen[1], top },
		                   { cen[0] + R * c0, cen[1] + R * s0, top },
		                   { cen[0] + R * c1, cen[1] + R * s1, top } };
		add_poly(b, 3, (const double (*)[3])w, clamp_rgb);
		double q[4][3] = { { cen[0] + R * c0, cen[1] + R * s0, cen[2] },
		                   { cen[0] + R * c1, cen[1] + R * s1, cen[2] },
		                   { cen[0] + R * c1, cen[1] + R * s1, top },
		                   { cen[0] + R * c0, cen[1] + R * s0, top } };
		add_poly(b, 4, (const double (*)[3])q, clamp_rgb);
	}
}

static void add_sheet(struct builder *b, const struct dc_scene *sc, const double *x,
                      const double *c, const struct dc_scale *s)
{
	static const double grey[3] = { 0.6, 0.6, 0.6 };
	const double span = s->hi - s->lo;
	for (int t = 0; t < sc->ntri; t++) {
		const int *v = sc->tri + 3 * t;
		double p[3][3], val = 0;
		int ok = 1;
		for (int j = 0; j < 3; j++) {
			for (int d = 0; d < 3; d++) {
				p[j][d] = x[3 * v[j] + d];
				ok = ok && isfinite(p[j][d]);
			}
			val += (c ? c[v[j]] : p[j][2]) / 3.0;
		}
		if (!ok)
			continue;
		double rgb[3];
		if (isfinite(val) && span > 0)
			dc_plot_cmap_rgb(s->diverging, (val - s->lo) / span, rgb);
		else
			memcpy(rgb, grey, sizeof rgb);
		add_poly(b, 3, (const double (*)[3])p, rgb);
	}
}

struct depth_key {
	double depth;
	int k;
};

static int far_first(const void *a, const void *b)
{
	double da = ((const struct depth_key *)a)->depth, db = ((const struct depth_key *)b)->depth;
	return (da < db) - (da > db);
}

int dc_view_build(struct dc_view *v, const struct dc_scene *sc, const struct dc_camera *cam,
                  const double *x, const double *c, const struct dc_scale *s,
                  const double box[6], char *err)
{
	memset(v, 0, sizeof *v);
	/* the sheet, the ring and the support (at most a torus like the ring) */
	const size_t cap = (size_t)sc->ntri + 2 * (size_t)RING_NU * RING_NV + 2 * CLAMP_NSEG;
	v->order = malloc(cap * sizeof *v->order);
	v->nv = malloc(cap * sizeof *v->nv);
	v->px = malloc(4 * cap * sizeof *v->px);
	v->py = malloc(4 * cap * sizeof *v->py);
	v->rgb = malloc(3 * cap * sizeof *v->rgb);
	double *depth = malloc(cap * sizeof *depth);
	struct depth_key *key = malloc(cap * sizeof *key);
	if (!v->order || !v->nv || !v->px || !v->py || !v->rgb || !depth || !key) {
		free(depth);
		free(key);
		dc_view_free(v);
		snprintf(err, DC_ERRLEN, "3-D view: out of memory for %zu polygons", cap);
		return DC_ENOMEM;
	}
	struct frame f;
	camera_frame(cam, box, &f);
	struct builder b = { v, &f, depth };
	add_sheet(&b, sc, x, c, s);
	add_torus(&b, 0.0, 0.0, sc->z_t, sc->R_t, sc->lip, ring_rgb);
	add_support(&b, sc, x);
	for (int k = 0; k < v->npoly; k++)
		key[k] = (struct depth_key){ depth[k], k };
	qsort(key, (size_t)v->npoly, sizeof *key, far_first);
	for (int k = 0; k < v->npoly; k++)
		v->order[k] = key[k].k;
	free(depth);
	free(key);
	/* the window: the projection of the cylinder about the axis that holds
	 * the box (the sheet is round: the box's corners would waste a third) */
	double R = 0;
	for (int k = 0; k < 4; k++)
		R = fmax(R, fabs(box[k]));
	v->win[0] = v->win[2] = INFINITY;
	v->win[1] = v->win[3] = -INFINITY;
	for (int k = 0; k < 2 * WINDOW_NSEG; k++) {
		double a = 2.0 * M_PI * (k % WINDOW_NSEG) / WINDOW_NSEG, sx, sy;
		double p[3] = { R * cos(a), R * sin(a), box[4 + k / WINDOW_NSEG] };
		project(&f, p, &sx, &sy);
		v->win[0] = fmin(v->win[0], sx);
		v->win[1] = fmax(v->win[1], sx);
		v->win[2] = fmin(v->win[2], sy);
		v->win[3] = fmax(v->win[3], sy);
	}
	return DC_OK;
}

void dc_view_free(struct dc_view *v)
{
	free(v->order);
	free(v->nv);
	free(v->px);
	free(v->py);
	free(v->rgb);
	memset(v, 0, sizeof *v);
}

/* ---- drawing ------------------------------------------------------------------- */

/* The colour bar of s in the normalized box [x0, x1] x [y0, y1]. */
static void colour_bar(const struct dc_scale *s, double x0, double x1, double y0, double y1)
{
	dc_plot_cmap(s->diverging);
	plvpor(x0, x1, y0, y1);
	plwind(0.0, 1.0, s->lo, s->hi);
	PLFLT bx[4] = { 0, 1, 1, 0 }, by[4] = { s->lo, s->lo, s->hi, s->hi };
	plgradient(4, bx, by, 90.0);
	plcol0(1);
	plbox("bc", 0, 0, "bcmtv", 0, 0);
	plmtex("t", 1.0, 0.5, 0.5, s->label);
}

void dc_view_draw(const struct dc_view *v, double x0, double x1, double y0, double y1,
                  const char *label, const struct dc_scale *s)
{
	const double w = x1 - x0, h = y1 - y0;
	double wx = v->win[1] - v->win[0], wy = v->win[3] - v->win[2];
	if (!(wx > 0) || !(wy > 0))
		return;
	plvpas(x0, x0 + view_share * w, y0, y1, wy / wx);
	plwind(v->win[0], v->win[1], v->win[2], v->win[3]);
	for (int j = 0; j < v->npoly; j++) {
		int k = v->order[j];
		const unsigned char *c = v->rgb + 3 * k;
		plscol0(FILL_COLOUR, c[0], c[1], c[2]);
		plcol0(FILL_COLOUR);
		plfill(v->nv[k], v->px + 4 * k, v->py + 4 * k);
	}
	plcol0(1);
	if (s->note)
		plmtex("b", 1.5, 0.5, 0.5, s->note);
	if (label) {
		/* "what: details" on two lines */
		const char *rest = strstr(label, ": ");
		char head[128];
		if (rest && (size_t)(rest - label) < sizeof head) {
			snprintf(head, sizeof head, "%.*s", (int)(rest - label), label);
			plmtex("t", 2.6, 0.5, 0.5, head);
			label = rest + 2;
		}
		plmtex("t", 1.0, 0.5, 0.5, label);
	}
	colour_bar(s, x0 + (view_share + 0.03) * w, x0 + (view_share + 0.055) * w, y0 + 0.15 * h,
	           y1 - 0.15 * h);
}

/* ---- the figure ------------------------------------------------------------------ */

struct sheet3d_fig {
	const struct dc_view *v;
	const struct dc_view_state *st;
	int nstate;
	const struct dc_scale *s;
	double y0, y1;   /* the views' vertical extent on the page */
};

/* A panel's width and margins above (two lines of label) and below [px]. */
enum { PANEL_W = 640, MARGIN_TOP = 80, MARGIN_BOTTOM = 16 };

static void draw_sheet3d(void *ctx)
{
	const struct sheet3d_fig *F = ctx;
	pladv(0);
	plschr(0, 0.8);
	for (int k = 0; k < F->nstate; k++) {
		double w = 1.0 / F->nstate, left = k * w;
		dc_view_draw(&F->v[k], left + 0.02 * w, left + w, F->y0, F->y1, F->st[k].label,
		             &F->s[k]);
	}
}

int dc_plot_sheet3d(const char *path, const struct dc_scene *sc, const struct dc_camera *cam,
                    const struct dc_view_state *st, int nstate, const struct dc_scale *s,
                    char *err)
{
	if (nstate < 1) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: no state to show", path);
		return DC_EINVAL;
	}
	struct dc_view *v = calloc((size_t)nstate, sizeof *v);
	if (!v) {
		snprintf(err, DC_ERRLEN, "cannot draw %.300s: out of memory", path);
		return DC_ENOMEM;
	}
	double box[6];
	dc_scene_box_init(sc, box);
	for (int k = 0; k < nstate; k++)
		dc_scene_box_grow(sc, st[k].x, box);
	int rc = DC_OK, built = 0;
	for (; rc == DC_OK && built < nstate; built++)
		rc = dc_view_build(&v[built], sc, cam, st[built].x, st[built].c, &s[built], box, err);
	if (rc == DC_OK) {
		/* the page as high as the views' aspect asks */
		double aspect = (v[0].win[3] - v[0].win[2]) / (v[0].win[1] - v[0].win[0]);
		int h = (int)lround(0.98 * view_share * PANEL_W * aspect) + MARGIN_TOP + MARGIN_BOTTOM;
		struct sheet3d_fig F = { v, st, nstate, s, (double)MARGIN_BOTTOM / h,
		                         1.0 - (double)MARGIN_TOP / h };
		rc = dc_plot_draw(path, PANEL_W * nstate, h, draw_sheet3d, &F, err);
	}
	for (int k = 0; k < built; k++)
		dc_view_free(&v[k]);
	free(v);
	return rc;
}

int dc_plot_sheet3d_states(const char *path, const struct dc_support *sup,
                           const struct dc_ring *r, const struct dc_plot_state *st,
                           int nstate, char *err)
{
	const struct dc_sheet *s = sup->sheet;
	enum { NMAX = 8 };
	struct dc_view_state vs[NMAX];
	struct dc_scene sc;
	struct dc_scale scale[NMAX];
	if (nstate > NMAX)
		nstate = NMAX;
	for (int k = 0; k < nstate; k++) {
		vs[k] = (struct dc_view_state){ st[k].label, st[k].x, NULL };
		dc_scale_start(&scale[k], 0, "z [mm]");
		dc_scale_grow(&scale[k], s->n, st[k].x + 2, 3);
		dc_scale_finish(&scale[k]);
	}
	int rc = dc_scene_init(&sc, sup, r, 0.9 * r->reach, err);
	if (rc != DC_OK)
		return rc;
	rc = dc_plot_sheet3d(path, &sc, &dc_camera_oblique, vs, nstate, scale, err);
	dc_scene_free(&sc);
	return rc;
}
