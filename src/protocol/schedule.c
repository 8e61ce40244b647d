/* The load schedule: the rows of a run, their confinement eps and load d
 * (dcone/experiment.h), and the grid's increment. */
#include <math.h>

#include "protocol/protocol.h"

int dc_experiment_hold_step(const struct dc_params *p)
{
	if (p->protocol != DC_PROTOCOL_DAMPED || !(p->hold_time > 0))
		return -1;
	/* the first grid row with eps >= hold_at_eps (to rounding) */
	double g = p->hold_at_eps / p->eps_max * (double)p->steps;
	int k = (int)ceil(g - 1e-9 * (g > 1 ? g : 1));
	return k < 0 ? 0 : (k > p->steps ? p->steps : k);
}

int dc_experiment_last_step(const struct dc_params *p)
{
	/* continuation: as many rows as its points, at most cont_points */
	if (p->protocol == DC_PROTOCOL_CONTINUATION)
		return p->cont_points;
	return p->steps + (dc_experiment_hold_step(p) >= 0);
}

/* The grid row of step k (the hold row is the grid row it holds). */
static int grid_row(const struct dc_params *p, int k)
{
	int kh = dc_experiment_hold_step(p);
	return kh >= 0 && k > kh ? k - 1 : k;
}

double dc_experiment_eps(const struct dc_params *p, int k)
{
	return p->eps_max * (double)grid_row(p, k) / (double)p->steps;
}

double dc_experiment_d(const struct dc_params *p, int k)
{
	return p->eps_max * (double)grid_row(p, k) / (double)p->steps * (p->R_r - p->R_c);
}

double dc_schedule_increment(const struct dc_params *p)
{
	return p->eps_max / p->steps * (p->R_r - p->R_c);
}

double dc_schedule_eps(const struct dc_params *p, double d)
{
	return d / (p->R_r - p->R_c);
}
