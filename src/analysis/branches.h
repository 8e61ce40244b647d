/* The branches of a continuation's path (protocol = continuation) read
 * from its rows: the critical points of the stable path and the snaps
 * that leave them, the critical point of the first cone, and the energy
 * barrier along each unstable segment (docs/output.md: summary.json's
 * "continuation", barriers.csv).  Pure functions over the rows in path
 * order (struct dc_step: n_neg, point, branch, d, eps, force, E).
 *
 * Around a fold f of the stable path: A, the stable branch that ends at f
 * (the rows of f's branch with n_neg = 0 up to f); S, the unstable
 * segment followed from f (the rows after f with n_neg >= 1, up to the
 * jump, the first row with n_neg = 0 or the fold where S turns); B, the
 * stable branch the jump lands on (the jump's branch, n_neg = 0). */
#ifndef DCONE_ANALYSIS_BRANCHES_H
#define DCONE_ANALYSIS_BRANCHES_H

#include "dcone/experiment.h"

/* A row's total energy, the sum of its terms' [mJ]. */
double dc_branch_energy(const struct dc_step *r);

/* 1 if row k is a fold (located or not, point 1 or 4). */
int dc_branch_is_fold(const struct dc_step *r);

/* 1 if row k (>= 1) is a critical point of the stable path: a fold or a
 * bifurcation with n_neg = 0 at row k - 1. */
int dc_branch_is_critical(const struct dc_step *rows, int k);

/* The row where the path is on a stable branch again after the critical
 * row c: the first row after c with n_neg = 0 (the jump from a fold; the
 * row after a bifurcation where the path goes on stable); nrows if none. */
int dc_branch_rejoin(const struct dc_step *rows, int nrows, int c);

/* The critical row c of the stable path whose snap holds row k,
 * c < k <= dc_branch_rejoin(c) (the rows of the unstable segment and the
 * row that rejoins a stable branch); -1 if none. */
int dc_branch_critical_of(const struct dc_step *rows, int nrows, int k);

/* The critical point of the first cone: k1 the first row with a major
 * cone (n_cones[k] > 0, one count per row), row the critical row whose
 * snap holds k1 (-1 where k1 lies on a smooth part of a branch: the cone
 * grew there without a snap, or where no row has a cone). */
struct dc_cone_fold {
	int row;                /* the critical row, -1 if none */
	int cone_row;           /* k1, -1 if no row has a cone */
	int n_cones;            /* n_cones[k1] */
};
void dc_branch_first_cone(const struct dc_step *rows, int nrows, const int *n_cones,
                          struct dc_cone_fold *cf);

/* The energy barrier at one row of S (the segment of the fold f of the
 * stable path): E_A and E_B the energies of A and B at the row's load,
 * each by cubic Hermite interpolation between the branch's two rows
 * either side of d, with E and its load derivative dE/dd = F (the
 * support's force) at both (NAN where the branch does not span d); err_A,
 * err_B bound the interpolation's error: 3 h^2 w / 8, h the two rows'
 * load spacing and w the change of dF/dd across the interval, estimated
 * as the largest difference of the secant slopes of F on it and its
 * neighbours (NAN without a neighbour). */
struct dc_barrier {
	int fold, row;          /* the rows (indices) of f and of the row of S */
	int fold_step;          /* f's step */
	double d, eps;          /* its load [mm] and eps */
	double E_S, E_A, E_B;   /* [mJ] */
	double form;            /* E_S - E_A: the barrier to the snap at d */
	double back;            /* E_S - E_B: the barrier back from B */
	double err_A, err_B;    /* [mJ] */
};
/* The barriers of every row of every S, in path order, into b (nrows
 * entries at most); returns their count. */
int dc_branch_barriers(const struct dc_step *rows, int nrows, struct dc_barrier *b);

#endif /* DCONE_ANALYSIS_BRANCHES_H */
