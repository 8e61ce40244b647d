/* A 3-D view of the sheet (src/plot/plot3d.c): its lattice triangles in
 * perspective, shaded, coloured by height or by a field, with the ring (a
 * torus) and the support (the clamp a short cylinder, the pinned circle a
 * thin torus), as the paper's figures show the sheet.  Drawn with PLplot after a projection of its own: the polygons
 * are projected, sorted far to near and filled in that order (the
 * painter's algorithm), each with the colour of its field scaled by a
 * Lambert term of its normal against a light above the camera. */
#ifndef DCONE_PLOT3D_H
#define DCONE_PLOT3D_H

#include "dcone/analysis.h"
#include "dcone/ring.h"
#include "dcone/sheet.h"
#include "support/support.h"

/* What is drawn besides the positions: built once per sheet. */
struct dc_scene {
	int n;                        /* particles */
	int ntri;
	int *tri;                     /* 3 ntri particle indices: the lattice triangles
	                                 (under a clamp, those with a vertex that is not
	                                 clamped: the clamp covers the others) */
	const unsigned char *fixed;   /* n, the support's */
	double R_t, z_t, lip;         /* the ring: centre-line radius and height, tube
	                                 radius drawn [mm] */
	enum dc_support_shape shape;  /* how the support is drawn */
	double R_support;             /* radius of the clamp's disk or the pinned
	                                 circle drawn [mm] */
	double tube;                  /* the pinned circle's tube radius drawn [mm] */
};

/* For the sheet of support sup (its triangles: dc_sheet_triangles, those
 * with a free vertex under a clamp), ring r drawn with tube radius lip
 * [mm]; sup and its sheet must outlive sc.  R_support: R_c, or q0 where
 * R_c is 0 (the centre particle). */
int dc_scene_init(struct dc_scene *sc, const struct dc_support *sup, const struct dc_ring *r,
                  double lip, char *err);
void dc_scene_free(struct dc_scene *sc);

/* The box [x0, x1, y0, y1, z0, z1] the views of one figure or movie share,
 * so that the sheet does not move on the page from one state to the next:
 * dc_scene_box_init gives the ring's, dc_scene_box_grow widens it to the
 * particles of x (3n; non-finite coordinates are skipped). */
void dc_scene_box_init(const struct dc_scene *sc, double box[6]);
void dc_scene_box_grow(const struct dc_scene *sc, const double *x, double box[6]);

/* The camera: it looks at the box's centre from azimuth azim [deg, from +x
 * towards +y] and elevation elev [deg, 90: straight down], from dist times
 * the box's half diagonal. */
struct dc_camera {
	double azim, elev, dist;
};
static const struct dc_camera dc_camera_oblique = { -60.0, 32.0, 4.0 };
static const struct dc_camera dc_camera_top = { -90.0, 90.0, 8.0 };

/* The colour scale of a field: lo..hi over the colour map (plot.c's:
 * diverging blue-white-red, else dark blue to yellow); label for the
 * colour bar, in PLplot's text escapes, with units. */
struct dc_scale {
	double lo, hi;
	int diverging;
	const char *label;
	const char *note;   /* below the view (NULL: none), e.g. how the scale was cut */
};

/* A scale fitted to values: dc_scale_start empties it, dc_scale_grow widens
 * it to the finite v[0], v[stride], ... (n values), dc_scale_finish makes a
 * diverging one symmetric about 0 and an empty or flat one of width > 0. */
void dc_scale_start(struct dc_scale *s, int diverging, const char *label);
void dc_scale_grow(struct dc_scale *s, int n, const double *v, int stride);
void dc_scale_finish(struct dc_scale *s);

/* One state projected: its polygons sorted for drawing.  Built outside
 * PLplot (it allocates), drawn inside a dc_plot_draw_fn (io.h). */
struct dc_view {
	int npoly;
	int *order;                  /* npoly: far to near */
	unsigned char *nv;           /* npoly: vertices of each (3 or 4) */
	double *px, *py;             /* 4 npoly: projected vertices */
	unsigned char *rgb;          /* 3 npoly: shaded colour */
	double win[4];               /* x0, x1, y0, y1 of the projected box */
};

/* Projects the scene at positions x (3n), each triangle coloured by the
 * mean of c (n) over its vertices (c NULL: by z) on scale s, seen by cam,
 * the page window fitted to the upright cylinder about the z axis that
 * holds box. */
int dc_view_build(struct dc_view *v, const struct dc_scene *sc, const struct dc_camera *cam,
                  const double *x, const double *c, const struct dc_scale *s,
                  const double box[6], char *err);
void dc_view_free(struct dc_view *v);

/* Inside a dc_plot_draw_fn: v in the page's normalized box [x0, x1] x [y0,
 * y1] (equal aspect, centred), label above it, the colour bar of s at its
 * right. */
void dc_view_draw(const struct dc_view *v, double x0, double x1, double y0, double y1,
                  const char *label, const struct dc_scale *s);

/* One state of a figure: positions x (3n), field c (n; NULL: height). */
struct dc_view_state {
	const char *label;
	const double *x;
	const double *c;
};

/* nstate panels side by side, state k on colour scale s[k], all in one box
 * (that of every state's positions), written to path atomically. */
int dc_plot_sheet3d(const char *path, const struct dc_scene *sc, const struct dc_camera *cam,
                    const struct dc_view_state *st, int nstate, const struct dc_scale *s,
                    char *err);

/* The figure of a run (figures/sheet3d.png): the states st[nstate] of its
 * top views (label and positions), each coloured by height on a scale of
 * its own (the wrinkles of an early state are a few tenths of a mm, the
 * cones of the end many mm), in one box, seen
 * obliquely (dc_camera_oblique); the ring r drawn where the sheet touches
 * it (its reach, a tenth thinner so that the sheet lying on it covers
 * it), the support at its particles (sup: the set-up's, its sheet the
 * states'). */
struct dc_plot_state;
int dc_plot_sheet3d_states(const char *path, const struct dc_support *sup,
                           const struct dc_ring *r, const struct dc_plot_state *st,
                           int nstate, char *err);

#endif /* DCONE_PLOT3D_H */
