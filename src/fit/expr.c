/* Expressions of named columns (dcone/fit.h): a recursive-descent parser
 * into a tree, evaluated per row.
 *
 *   expr   = term { ("+" | "-") term }
 *   term   = unary { ("*" | "/") unary }
 *   unary  = "-" unary | power
 *   power  = atom [ "^" unary ]          (right-associative)
 *   atom   = number | name | func "(" expr ")" | "(" expr ")"
 *
 * Every nesting (a group, a function's argument, a unary minus, an
 * exponent) goes through parse_unary, which counts it: deeper than
 * DEPTH_MAX is an error, so the recursion stays within the stack whatever
 * the text. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dcone/fit.h"

enum { DEPTH_MAX = 200 };

enum node_kind { N_NUM, N_VAR, N_NEG, N_ADD, N_SUB, N_MUL, N_DIV, N_POW, N_FUNC };

static const struct {
	const char *name;
	double (*fn)(double);
} funcs[] = {
	{ "sqrt", sqrt }, { "ln", log }, { "log", log }, { "log10", log10 }, { "exp", exp },
	{ "abs", fabs },
};

struct node {
	enum node_kind kind;
	double num;
	int var, func;
	struct node *a, *b;
};

struct dc_expr {
	struct node *root;
};

struct parser {
	const char *text, *p;
	int (*lookup)(void *ctx, const char *name);
	void *ctx;
	char *err;
	int failed;
	int depth;   /* parse_unary calls open now */
};

static void node_free(struct node *n)
{
	if (!n)
		return;
	node_free(n->a);
	node_free(n->b);
	free(n);
}

static struct node *node_new(struct parser *P, enum node_kind k, struct node *a,
                             struct node *b)
{
	struct node *n = calloc(1, sizeof *n);
	if (!n) {
		if (!P->failed)
			snprintf(P->err, DC_ERRLEN, "out of memory parsing '%.200s'", P->text);
		P->failed = 1;
		node_free(a);
		node_free(b);
		return NULL;
	}
	n->kind = k;
	n->a = a;
	n->b = b;
	return n;
}

static void fail(struct parser *P, const char *what)
{
	if (!P->failed)
		snprintf(P->err, DC_ERRLEN, "expression '%.200s': %s at column %d", P->text, what,
		         (int)(P->p - P->text) + 1);
	P->failed = 1;
}

static void skip_blanks(struct parser *P)
{
	while (isspace((unsigned char)*P->p))
		P->p++;
}

static struct node *parse_expr(struct parser *P);
static struct node *parse_unary(struct parser *P);

/* '(' expr ')', at the '(' */
static struct node *parse_group(struct parser *P)
{
	P->p++;
	struct node *n = parse_expr(P);
	skip_blanks(P);
	if (!P->failed && *P->p == ')')
		P->p++;          /* never past the end: on a failure P->p stays put */
	else
		fail(P, "expected ')'");
	if (P->failed) {
		node_free(n);
		return NULL;
	}
	return n;
}

static struct node *parse_atom(struct parser *P)
{
	skip_blanks(P);
	const char *s = P->p;
	if (*s == '(')
		return parse_group(P);
	if (isdigit((unsigned char)*s) || (*s == '.' && isdigit((unsigned char)s[1]))) {
		char *end;
		double v = strtod(s, &end);
		P->p = end;
		struct node *n = node_new(P, N_NUM, NULL, NULL);
		if (n)
			n->num = v;
		return n;
	}
	if (isalpha((unsigned char)*s) || *s == '_') {
		size_t len = 1;
		while (isalnum((unsigned char)s[len]) || s[len] == '_')
			len++;
		char name[128];
		if (len >= sizeof name) {
			fail(P, "name too long");
			return NULL;
		}
		memcpy(name, s, len);
		name[len] = '\0';
		P->p = s + len;
		skip_blanks(P);
		if (*P->p == '(') {
			for (size_t f = 0; f < sizeof funcs / sizeof funcs[0]; f++)
				if (strcmp(funcs[f].name, name) == 0) {
					struct node *arg = parse_group(P);
					if (!arg)
						return NULL;
					struct node *n = node_new(P, N_FUNC, arg, NULL);
					if (n)
						n->func = (int)f;
					return n;
				}
			P->p = s;
			char msg[200];
			snprintf(msg, sizeof msg, "unknown function '%s' (sqrt, ln, log, log10, exp, abs)",
			         name);
			fail(P, msg);
			return NULL;
		}
		int var = P->lookup(P->ctx, name);
		if (var < 0) {
			P->p = s;
			char msg[200];
			snprintf(msg, sizeof msg, "unknown name '%s'", name);
			fail(P, msg);
			return NULL;
		}
		struct node *n = node_new(P, N_VAR, NULL, NULL);
		if (n)
			n->var = var;
		return n;
	}
	fail(P, *s ? "expected a number, a name or '('" : "unexpected end");
	return NULL;
}

static struct node *parse_power(struct parser *P)
{
	struct node *a = parse_atom(P);
	if (!a)
		return NULL;
	skip_blanks(P);
	if (*P->p != '^')
		return a;
	P->p++;
	struct node *b = parse_unary(P);
	if (!b) {
		node_free(a);
		return NULL;
	}
	return node_new(P, N_POW, a, b);
}

static struct node *parse_unary_nested(struct parser *P)
{
	skip_blanks(P);
	if (*P->p == '-') {
		P->p++;
		struct node *a = parse_unary(P);
		return a ? node_new(P, N_NEG, a, NULL) : NULL;
	}
	if (*P->p == '+')
		P->p++;
	return parse_power(P);
}

static struct node *parse_unary(struct parser *P)
{
	if (P->depth >= DEPTH_MAX) {
		char msg[80];
		snprintf(msg, sizeof msg, "nested deeper than %d levels", DEPTH_MAX);
		fail(P, msg);
		return NULL;
	}
	P->depth++;
	struct node *n = parse_unary_nested(P);
	P->depth--;
	return n;
}

static struct node *parse_binary(struct parser *P, int level)
{
	struct node *a = level == 0 ? parse_binary(P, 1) : parse_unary(P);
	while (a) {
		skip_blanks(P);
		char c = *P->p;
		enum node_kind k;
		if (level == 0 && (c == '+' || c == '-'))
			k = c == '+' ? N_ADD : N_SUB;
		else if (level == 1 && (c == '*' || c == '/'))
			k = c == '*' ? N_MUL : N_DIV;
		else
			break;
		P->p++;
		struct node *b = level == 0 ? parse_binary(P, 1) : parse_unary(P);
		if (!b) {
			node_free(a);
			return NULL;
		}
		a = node_new(P, k, a, b);
	}
	return a;
}

static struct node *parse_expr(struct parser *P)
{
	return parse_binary(P, 0);
}

int dc_expr_parse(struct dc_expr **e, const char *text,
                  int (*lookup)(void *ctx, const char *name), void *ctx, char *err)
{
	struct parser P = { text, text, lookup, ctx, err, 0, 0 };
	*e = NULL;
	struct node *root = parse_expr(&P);
	skip_blanks(&P);
	if (root && *P.p != '\0')
		fail(&P, "unexpected text");
	if (P.failed || !root) {
		node_free(root);
		return P.failed && strstr(err, "out of memory") ? DC_ENOMEM : DC_EINVAL;
	}
	*e = malloc(sizeof **e);
	if (!*e) {
		node_free(root);
		snprintf(err, DC_ERRLEN, "out of memory parsing '%.200s'", text);
		return DC_ENOMEM;
	}
	(*e)->root = root;
	return DC_OK;
}

static double eval(const struct node *n, const double *v)
{
	switch (n->kind) {
	case N_NUM: return n->num;
	case N_VAR: return v[n->var];
	case N_NEG: return -eval(n->a, v);
	case N_ADD: return eval(n->a, v) + eval(n->b, v);
	case N_SUB: return eval(n->a, v) - eval(n->b, v);
	case N_MUL: return eval(n->a, v) * eval(n->b, v);
	case N_DIV: return eval(n->a, v) / eval(n->b, v);
	case N_POW: return pow(eval(n->a, v), eval(n->b, v));
	case N_FUNC: return funcs[n->func].fn(eval(n->a, v));
	}
	return NAN;
}

double dc_expr_eval(const struct dc_expr *e, const double *vars)
{
	return eval(e->root, vars);
}

void dc_expr_free(struct dc_expr *e)
{
	if (!e)
		return;
	node_free(e->root);
	free(e);
}
