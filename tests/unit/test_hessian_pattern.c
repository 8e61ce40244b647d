/* The fixed sparse pattern of the Hessian: a valid upper-triangular CSC
 * matrix over the free dofs only, with exactly one 3x3 block for every pair
 * of free particles that share a bond or a triplet (and the diagonal
 * blocks), and term slots that write where they claim to. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "testutil.h"

enum fixed_set { FIX_CLAMP, FIX_CLAMP_AND_EDGE, FIX_RANDOM, FIX_NONE, NFIXSETS };
static const char *const fix_name[] = { "clamp", "clamp and edge", "random 30%", "none" };

static unsigned char *make_fixed(const struct dc_sheet *s, enum fixed_set which)
{
	unsigned char *fx = calloc((size_t)s->n, 1);
	assert_non_null(fx);
	struct tu_rng rng;
	tu_rng_seed(&rng, 4242);
	for (int i = 0; i < s->n; i++)
		switch (which) {
		case FIX_CLAMP: fx[i] = s->clamped[i]; break;
		case FIX_CLAMP_AND_EDGE:
			fx[i] = s->clamped[i] || s->r0[i] > s->p.R_p - s->p.q0;
			break;
		case FIX_RANDOM: fx[i] = tu_rng_uniform(&rng) < 0.3; break;
		default: fx[i] = 0; break;
		}
	return fx;
}

static int cmp_long(const void *a, const void *b)
{
	long x = *(const long *)a, y = *(const long *)b;
	return (x > y) - (x < y);
}

static void push_pair(long *v, long *m, const struct dc_hess *H, int i, int j)
{
	const int a = H->dof[i], b = H->dof[j];
	if (a >= 0 && b >= 0)
		v[(*m)++] = a < b ? (long)a * H->nfree + b : (long)b * H->nfree + a;
}

/* Unique unordered pairs of free particles sharing a term, as p * nfree + q
 * with dof p < dof q, sorted. */
static long *coupled_pairs(const struct dc_sheet *s, const struct dc_hess *H, long *np)
{
	long *v = malloc(((size_t)s->bonds.n + 3 * (size_t)s->trip.n + 1) * sizeof *v);
	assert_non_null(v);
	long m = 0;
	for (int t = 0; t < s->bonds.n; t++)
		push_pair(v, &m, H, s->bonds.ij[2 * t], s->bonds.ij[2 * t + 1]);
	for (int t = 0; t < s->trip.n; t++) {
		const int *q = s->trip.ijk + 3 * t;
		push_pair(v, &m, H, q[0], q[1]);
		push_pair(v, &m, H, q[1], q[2]);
		push_pair(v, &m, H, q[0], q[2]);
	}
	qsort(v, (size_t)m, sizeof *v, cmp_long);
	long u = 0;
	for (long k = 0; k < m; k++)
		if (u == 0 || v[k] != v[u - 1])
			v[u++] = v[k];
	*np = u;
	return v;
}

static void check_pattern(const struct dc_sheet *s, const unsigned char *fixed,
                          const char *what)
{
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, s, fixed, err), DC_OK);
	const int n = s->n;
	/* fixed particles have no dofs; the free ones are numbered 0..nfree-1 */
	int nfixed = 0;
	for (int i = 0; i < n; i++) {
		if (fixed[i]) {
			nfixed++;
			assert_int_equal(H.dof[i], -1);
		} else {
			assert_true(H.dof[i] >= 0 && H.dof[i] < H.nfree);
			assert_int_equal(H.part[H.dof[i]], i);
		}
	}
	assert_int_equal(H.n, n);
	assert_int_equal(H.nfree, n - nfixed);
	assert_int_equal(H.ncol, 3 * H.nfree);
	/* CSC: column pointers, rows strictly increasing, upper triangle, the
	 * diagonal present */
	assert_true(H.colp[0] == 0 && H.colp[H.ncol] == H.nnz);
	for (int c = 0; c < H.ncol; c++) {
		assert_true(H.colp[c + 1] > H.colp[c]);
		for (long k = H.colp[c]; k < H.colp[c + 1]; k++) {
			assert_true(H.rowi[k] >= 0 && H.rowi[k] <= c);
			if (k > H.colp[c])
				assert_true(H.rowi[k] > H.rowi[k - 1]);
		}
		assert_int_equal(H.rowi[H.colp[c + 1] - 1], c);
	}
	/* every coupled pair has its full 3x3 block, every free particle its
	 * diagonal block (upper triangle), and there is nothing else: the
	 * number of entries is exactly 9 per pair plus 6 per particle */
	long np;
	long *pairs = coupled_pairs(s, &H, &np);
	for (long k = 0; k < np; k++) {
		const int p = (int)(pairs[k] / H.nfree), q = (int)(pairs[k] % H.nfree);
		for (int a = 0; a < 3; a++)
			for (int c = 0; c < 3; c++)
				if (!tu_hess_has(&H, 3 * p + a, 3 * q + c))
					fail_msg("%s: no entry (%d, %d) for the pair of particles "
					         "%d, %d", what, 3 * p + a, 3 * q + c, H.part[p],
					         H.part[q]);
	}
	for (int p = 0; p < H.nfree; p++)
		for (int a = 0; a < 3; a++)
			for (int c = a; c < 3; c++)
				assert_true(tu_hess_has(&H, 3 * p + a, 3 * p + c));
	assert_int_equal(H.nnz, 9 * np + 6L * H.nfree);
	print_message("%s: %d free of %d, %ld coupled pairs, %ld entries\n", what,
	              H.nfree, n, np, H.nnz);
	free(pairs);
	dc_hess_free(&H);
}

static void test_pattern(void **state)
{
	(void)state;
	const double cases[][3] = { { 6.0, 1.0, 1.0 }, { 7.3, 0.61, 0.0 }, { 4.0, 1.0, 2.0 } };
	for (int c = 0; c < 3; c++) {
		struct dc_sheet s;
		tu_sheet_build(&s, cases[c][0], cases[c][1], cases[c][2], 1.0, 1.0);
		for (int w = 0; w < NFIXSETS; w++) {
			unsigned char *fx = make_fixed(&s, (enum fixed_set)w);
			check_pattern(&s, fx, fix_name[w]);
			free(fx);
		}
		dc_sheet_free(&s);
	}
}

/* Adding a block through a slot writes exactly the entries of that block
 * (transposed where the slot says so) and nothing else. */
static void check_slot(struct dc_hess *H, int slot, int pi, int pj, const char *what)
{
	const int di = H->dof[pi], dj = H->dof[pj];
	if (di < 0 || dj < 0) {
		assert_int_equal(slot, -1);
		return;
	}
	assert_true(slot != -1);
	double B[9];
	for (int e = 0; e < 9; e++)
		B[e] = 1.0 + e; /* distinct, exactly representable */
	if (di == dj) /* a diagonal block is symmetric */
		for (int a = 0; a < 3; a++)
			for (int c = 0; c < a; c++)
				B[3 * a + c] = B[3 * c + a];
	dc_hess_zero(H);
	dc_hess_add(H, slot, B);
	double sum = 0.0, want = 0.0;
	for (long k = 0; k < H->nnz; k++)
		sum += H->val[k];
	for (int a = 0; a < 3; a++)
		for (int c = 0; c < 3; c++) {
			/* B[3a + c] = d2E / dx_pi,a dx_pj,c */
			double got = dc_hess_get(H, 3 * di + a, 3 * dj + c);
			if (got != B[3 * a + c])
				fail_msg("%s: slot %d (particles %d, %d) put %g at (%d, %d), "
				         "expected %g", what, slot, pi, pj, got, 3 * di + a,
				         3 * dj + c, B[3 * a + c]);
			if (di != dj || a <= c)
				want += B[3 * a + c];
		}
	assert_true(sum == want); /* nothing written elsewhere */
}

/* The sheet with every bond and triplet turned round (j, i) and (k, j, i):
 * the same energy, but now every off-diagonal slot is a transposed one.
 * The lattice numbers particles so that every term runs from lower to higher
 * free index, so without this the transposed branch of dc_hess_add (slot
 * -2 - b) would never run.  Shares everything else with s; free the two
 * arrays only. */
static struct dc_sheet turned_round(const struct dc_sheet *s)
{
	struct dc_sheet r = *s;
	r.bonds.ij_forces = NULL;   /* s's order would not be r's terms */
	r.trip.ijk_forces = NULL;
	r.bonds.ij = malloc(2 * (size_t)s->bonds.n * sizeof(int));
	r.trip.ijk = malloc(3 * (size_t)s->trip.n * sizeof(int));
	assert_non_null(r.bonds.ij);
	assert_non_null(r.trip.ijk);
	for (int t = 0; t < s->bonds.n; t++) {
		r.bonds.ij[2 * t] = s->bonds.ij[2 * t + 1];
		r.bonds.ij[2 * t + 1] = s->bonds.ij[2 * t];
	}
	for (int t = 0; t < s->trip.n; t++)
		for (int a = 0; a < 3; a++)
			r.trip.ijk[3 * t + a] = s->trip.ijk[3 * t + 2 - a];
	return r;
}

static void check_all_slots(const struct dc_sheet *s, const unsigned char *fx,
                            long *ntransposed)
{
	char err[DC_ERRLEN];
	struct dc_hess H;
	assert_int_equal(dc_hess_build(&H, s, fx, err), DC_OK);
	for (int t = 0; t < s->bonds.n; t++) {
		const int i = s->bonds.ij[2 * t], j = s->bonds.ij[2 * t + 1];
		const int *sl = H.bond_slot + 3 * t;
		check_slot(&H, sl[0], i, i, "bond ii");
		check_slot(&H, sl[1], j, j, "bond jj");
		check_slot(&H, sl[2], i, j, "bond ij");
		*ntransposed += sl[2] < -1;
	}
	for (int t = 0; t < s->trip.n; t++) {
		const int *q = s->trip.ijk + 3 * t;
		const int *sl = H.trip_slot + 6 * t;
		check_slot(&H, sl[0], q[0], q[0], "triplet ii");
		check_slot(&H, sl[1], q[1], q[1], "triplet jj");
		check_slot(&H, sl[2], q[2], q[2], "triplet kk");
		check_slot(&H, sl[3], q[0], q[1], "triplet ij");
		check_slot(&H, sl[4], q[1], q[2], "triplet jk");
		check_slot(&H, sl[5], q[0], q[2], "triplet ik");
		for (int a = 3; a < 6; a++)
			*ntransposed += sl[a] < -1;
	}
	/* dc_hess_add_diag: the particle's diagonal block, nothing for a
	 * fixed particle */
	const double B[9] = { 1, 2, 3, 2, 5, 6, 3, 6, 9 };
	for (int i = 0; i < s->n; i++) {
		dc_hess_zero(&H);
		dc_hess_add_diag(&H, i, B);
		double sum = 0.0;
		for (long k = 0; k < H.nnz; k++)
			sum += H.val[k];
		if (H.dof[i] < 0) {
			assert_true(sum == 0.0);
			continue;
		}
		assert_true(sum == 1 + 2 + 3 + 5 + 6 + 9);
		for (int a = 0; a < 3; a++)
			for (int c = 0; c < 3; c++)
				assert_true(dc_hess_get(&H, 3 * H.dof[i] + a, 3 * H.dof[i] + c)
				            == B[3 * a + c]);
	}
	dc_hess_free(&H);
}

static void test_slots(void **state)
{
	(void)state;
	struct dc_sheet s;
	tu_sheet_build(&s, 5.0, 1.0, 1.0, 1.0, 1.0);
	struct dc_sheet r = turned_round(&s);
	for (int w = 0; w < NFIXSETS; w++) {
		unsigned char *fx = make_fixed(&s, (enum fixed_set)w);
		long tr_s = 0, tr_r = 0;
		check_all_slots(&s, fx, &tr_s);
		check_all_slots(&r, fx, &tr_r);
		/* as built no slot is transposed; turned round, every coupled one */
		assert_int_equal(tr_s, 0);
		assert_true(tr_r > 0);
		free(fx);
	}
	/* the pattern does not depend on the orientation of the terms */
	unsigned char *fx = make_fixed(&s, FIX_CLAMP);
	check_pattern(&r, fx, "clamp, terms turned round");
	free(fx);
	free(r.bonds.ij);
	free(r.trip.ijk);
	/* everything fixed: refused with a message */
	unsigned char *all = malloc((size_t)s.n);
	assert_non_null(all);
	memset(all, 1, (size_t)s.n);
	struct dc_hess H;
	char err[DC_ERRLEN] = "";
	assert_int_equal(dc_hess_build(&H, &s, all, err), DC_EINVAL);
	assert_true(strlen(err) > 0);
	free(all);
	dc_sheet_free(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_pattern),
		cmocka_unit_test(test_slots),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
