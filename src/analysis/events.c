/* Events of a run: every change of the number of major cones, the first
 * cone's critical force and strain, and the run's summary numbers. */
#include <math.h>
#include <stdio.h>

#include "dcone/analysis.h"

static double circ_dist(double a, double b)
{
	double d = fmod(fabs(a - b), 2.0 * M_PI);
	return d > M_PI ? 2.0 * M_PI - d : d;
}

/* Mean half-angle of the major cones in [c0, c1). */
static double mean_major(const struct dc_cone *c, int c0, int c1)
{
	double s = 0;
	int n = 0;
	for (int k = c0; k < c1; k++)
		if (c[k].major) {
			s += c[k].half_angle;
			n++;
		}
	return n ? s / n : NAN;
}

/* Major cones of the new list [b0, b1) not matched to a major cone of the
 * old list [a0, a1): greedy matching by increasing centre distance, a pair
 * allowed while the distance is below the larger half-angle.  Returns the
 * number of unmatched new cones, the widest of them in *widest (-1 none). */
enum { MATCH_MAX = 256 };
static int unmatched(const struct dc_cone *c, int a0, int a1, int b0, int b1, int *widest)
{
	unsigned char used_a[MATCH_MAX] = { 0 }, used_b[MATCH_MAX] = { 0 };
	int na = a1 - a0, nb = b1 - b0;
	if (na > MATCH_MAX)
		na = MATCH_MAX;
	if (nb > MATCH_MAX)
		nb = MATCH_MAX;
	for (;;) {
		double best = INFINITY;
		int bi = -1, bj = -1;
		for (int i = 0; i < na; i++) {
			const struct dc_cone *p = &c[a0 + i];
			if (used_a[i] || !p->major)
				continue;
			for (int j = 0; j < nb; j++) {
				const struct dc_cone *q = &c[b0 + j];
				if (used_b[j] || !q->major)
					continue;
				double d = circ_dist(p->centre, q->centre);
				if (d < fmax(p->half_angle, q->half_angle) && d < best) {
					best = d;
					bi = i;
					bj = j;
				}
			}
		}
		if (bi < 0)
			break;
		used_a[bi] = used_b[bj] = 1;
	}
	int n = 0;
	*widest = -1;
	for (int j = 0; j < nb; j++) {
		const struct dc_cone *q = &c[b0 + j];
		if (used_b[j] || !q->major)
			continue;
		n++;
		if (*widest < 0 || q->half_angle > c[*widest].half_angle)
			*widest = b0 + j;
	}
	return n;
}

int dc_events_find(int nstep, const double *eps, const double *force,
                   const int *n_cones, const int *cone_start,
                   const struct dc_cone *cones, const int *n_w,
                   struct dc_event *ev, int cap, struct dc_summary *sum, char *err)
{
	struct dc_summary S = { 0 };
	S.first_step = S.F_c_step = S.w_step = -1;
	S.F_c = S.eps_c = S.eps_first = S.drop_first = S.eps_w = NAN;
	S.theta_c_first = S.theta_c = NAN;
	S.n_w_onset = -1;
	S.n_narrow_max = -1;
	*sum = S;
	if (nstep < 1) {
		snprintf(err, DC_ERRLEN, "events: nstep = %d, need at least one step", nstep);
		return DC_EINVAL;
	}
	int lists = cone_start && cones;
	if (lists) {
		for (int k = 0; k < nstep; k++) {
			int nm = 0;
			if (cone_start[k + 1] < cone_start[k]) {
				snprintf(err, DC_ERRLEN, "events: cone_start decreases at step %d", k);
				return DC_EINVAL;
			}
			for (int j = cone_start[k]; j < cone_start[k + 1]; j++)
				nm += cones[j].major;
			if (nm != n_cones[k]) {
				snprintf(err, DC_ERRLEN,
				         "events: step %d has n_cones = %d but %d major cones in its list",
				         k, n_cones[k], nm);
				return DC_EINVAL;
			}
			if (cone_start[k + 1] - cone_start[k] > MATCH_MAX) {
				snprintf(err, DC_ERRLEN, "events: step %d has %d cones, more than %d", k,
				         cone_start[k + 1] - cone_start[k], MATCH_MAX);
				return DC_EINVAL;
			}
		}
		S.n_narrow_max = 0;
	}
	for (int k = 0; k < nstep; k++) {
		if (n_cones[k] > S.N_max)
			S.N_max = n_cones[k];
		if (S.first_step < 0 && n_cones[k] > 0)
			S.first_step = k;
		if (n_w && S.w_step < 0 && n_w[k] > 0) {
			S.w_step = k;
			S.eps_w = eps[k];
		}
		if (lists) {
			int nn = cone_start[k + 1] - cone_start[k] - n_cones[k];
			if (nn > S.n_narrow_max)
				S.n_narrow_max = nn;
		}
		if (k == 0 || n_cones[k] == n_cones[k - 1])
			continue;
		struct dc_event e = { k, eps[k], force[k - 1], force[k], n_cones[k - 1], n_cones[k],
		                      -1, NAN, NAN, NAN };
		if (lists) {
			int w;
			e.n_new = unmatched(cones, cone_start[k - 1], cone_start[k], cone_start[k],
			                    cone_start[k + 1], &w);
			if (w >= 0) {
				e.centre = cones[w].centre;
				e.theta_c = cones[w].half_angle;
			}
		}
		if (S.n_events < cap)
			ev[S.n_events] = e;
		S.n_events++;
	}
	S.n_cones_end = n_cones[nstep - 1];
	int k1 = S.first_step;
	if (k1 >= 0) {
		S.eps_first = eps[k1];
		if (k1 > 0) {
			int kp = 0;
			for (int k = 1; k < k1; k++)
				if (force[k] > force[kp])
					kp = k;
			S.F_c_step = kp;
			S.F_c = force[kp];
			S.eps_c = eps[kp];
			S.drop_first = force[k1 - 1] - force[k1];
			if (n_w)
				S.n_w_onset = n_w[k1 - 1];
		}
		if (lists) {
			S.theta_c_first = mean_major(cones, cone_start[k1], cone_start[k1 + 1]);
			S.theta_c = mean_major(cones, cone_start[nstep - 1], cone_start[nstep]);
		}
	}
	*sum = S;
	return DC_OK;
}
