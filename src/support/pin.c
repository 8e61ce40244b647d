/* The pin: particles on the circle r = R_c about the sheet centre are held
 * at their reference positions in plane and moved rigidly up by the load
 * d; nothing else is constrained, so the sheet is free to rotate about
 * that circle (no moment is imposed there) and free inside it.
 *
 * Which particles.  A bending triplet (i, j, k) whose two particles are
 * both held fixes the slope of the sheet along it: a closed ring of
 * lattice neighbours along the circle (e.g. every particle with |r0 - R_c|
 * <= q0/2) holds the sheet's slope across the circle wherever the ring
 * turns or is two particles thick, and acts as a clamp (measured on the
 * small case R_p 6, R_r 4, R_c 2, h 0.05 mm at d = h/20: the force 1.18,
 * 0.90 and 1.02 times the clamp's at q0 = 0.5, 0.25, 0.125 mm).  So the pin
 * holds particles of which no two share a bond or a triplet (lattice
 * offsets e_k and 2 e_k apart: at least sqrt(3) q0 apart), taken nearest
 * the circle first:
 *   candidates  C = { i : |r0_i - R_c| <= q0/2 }  (1e-9 q0 slack),
 *   in order of |r0_i - R_c| (then index), i is pinned unless a pinned
 *   particle shares a bond or a triplet with it.
 * Each triplet then holds at most one pinned particle, which imposes a
 * position and no slope.  The pinned particles go all round: every
 * candidate is pinned or shares a bond or triplet with a pinned one (at
 * most 2 q0 from it), and the candidates form a closed band (no bond joins
 * r0 < R_c - q0/2 to r0 > R_c + q0/2: |r0_i - r0_j| <= q0), so two
 * neighbours along the circle are at most 2 q0 + q0 + 2 q0 = 5 q0 apart
 * (tests/unit/test_pin.c checks both on several lattices).  The centre
 * particle must be free: R_c > q0/2 (the parameter table refuses a smaller
 * R_c for support = pin).
 *
 * Reported force: the reaction on the pinned particles, dE/dd = -sum of
 * their f_z [N], as the clamp's; load: their mean height [mm]. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "support/support.h"

/* A candidate: its distance from the circle [mm] and index. */
struct cand {
	double dist;
	int i;
};

static int nearest_first(const void *a, const void *b)
{
	const struct cand *x = a, *y = b;
	if (x->dist != y->dist)
		return x->dist < y->dist ? -1 : 1;
	return (x->i > y->i) - (x->i < y->i);
}

/* 1 if lattice sites i and j share a bond or a bending triplet: their
 * offset is e_k or 2 e_k for a lattice direction e_k (or minus it). */
static int share_term(const struct dc_sheet *s, int i, int j)
{
	const int da = s->ia[j] - s->ia[i], db = s->ib[j] - s->ib[i];
	const int m = abs(da) > abs(db) ? abs(da) : abs(db);
	if (m < 1 || m > 2)
		return 0;
	/* e_k = (1, 0), (0, 1), (-1, 1) in (ia, ib) */
	return (db == 0) || (da == 0) || (da == -db);
}

static int pin_init(struct dc_support *s, const struct dc_params *p, char *err)
{
	(void)p;
	const struct dc_sheet *sh = s->sheet;
	const double R_c = sh->p.R_c, half = 0.5 * sh->p.q0 + 1e-9 * sh->p.q0;
	unsigned char *pinned = calloc((size_t)sh->n, 1);
	struct cand *c = NULL;
	int nc = 0, *held = NULL, nh = 0;
	for (int i = 0; i < sh->n; i++)
		nc += fabs(sh->r0[i] - R_c) <= half;
	c = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *c);
	held = malloc((size_t)(nc > 0 ? nc : 1) * sizeof *held);
	if (!pinned || !c || !held) {
		snprintf(err, DC_ERRLEN, "out of memory for %d particles", sh->n);
		free(pinned);
		free(c);
		free(held);
		return DC_ENOMEM;
	}
	nc = 0;
	for (int i = 0; i < sh->n; i++)
		if (fabs(sh->r0[i] - R_c) <= half)
			c[nc++] = (struct cand){ fabs(sh->r0[i] - R_c), i };
	qsort(c, (size_t)nc, sizeof *c, nearest_first);
	for (int k = 0; k < nc; k++) {
		int free_of_others = 1;
		for (int m = 0; m < nh && free_of_others; m++)
			free_of_others = !share_term(sh, c[k].i, held[m]);
		if (free_of_others) {
			held[nh++] = c[k].i;
			pinned[c[k].i] = 1;
		}
	}
	free(c);
	free(held);
	if (pinned[sh->centre] || nh < 3) {
		snprintf(err, DC_ERRLEN, "support = pin needs R_c > q0/2 = %g mm (R_c = %g mm): "
		         "the pinned circle's particles, within q0/2 of r = R_c, would hold the "
		         "centre particle", 0.5 * sh->p.q0, R_c);
		free(pinned);
		return DC_EINVAL;
	}
	s->data = pinned;
	s->fixed = pinned;
	return DC_OK;
}

static void pin_release(struct dc_support *s)
{
	free(s->data);
}

const struct dc_support_ops dc_support_pin = {
	.name = "pin",
	.held = "pinned",
	.how = "pinned on the circle r = R_c",
	.load_on = "pinned circle",
	.shape = DC_SUPPORT_SHAPE_CIRCLE,
	.init = pin_init,
	.release = pin_release,
	.place = dc_support_rigid_place,
	.force = dc_support_rigid_force,
	.load = dc_support_rigid_load,
};
