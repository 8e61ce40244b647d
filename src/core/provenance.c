/* Provenance of a run: this build and this machine (dcone/provenance.h). */
#define _GNU_SOURCE   /* dladdr, RTLD_NOLOAD (glibc) */
#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cholmod.h>
#include <plplot/plplot.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "dcone/dcone.h"
#include "dcone/provenance.h"
#include "dcone_buildinfo.h"

static const char unknown[] = "unknown";

/* A BLAS routine the library calls (src/linalg/split.c): where it comes from
 * is the BLAS of the run (Debian chooses it at run time, by alternatives). */
void dtrmv_(const char *uplo, const char *trans, const char *diag, const int *n,
            const double *a, const int *lda, double *x, const int *incx);

/* src (NULL or empty: "unknown") into dst, cut to len - 1 bytes. */
static void copy(char *dst, size_t len, const char *src)
{
	if (!src || !src[0])
		src = unknown;
	size_t n = strlen(src);
	if (n >= len)
		n = len - 1;
	memmove(dst, src, n);
	dst[n] = '\0';
}

/* "MAJOR.MINOR.PATCH" of run time, and "(built with ...)" if the headers
 * the build saw had another. */
static void version3(char *buf, size_t len, const int run[3], int b0, int b1, int b2)
{
	int n = snprintf(buf, len, "%d.%d.%d", run[0], run[1], run[2]);
	if ((run[0] != b0 || run[1] != b1 || run[2] != b2) && n > 0 && (size_t)n < len)
		snprintf(buf + n, len - (size_t)n, " (built with %d.%d.%d)", b0, b1, b2);
}

/* The first "model name" of /proc/cpuinfo (read for at most 256 KiB). */
static void cpu_model(char *buf, size_t len)
{
	static const char key[] = "model name";
	char line[512];
	size_t read = 0;
	FILE *f = fopen("/proc/cpuinfo", "r");

	copy(buf, len, NULL);
	if (!f)
		return;
	while (read < (size_t)256 * 1024 && fgets(line, sizeof line, f)) {
		read += strlen(line);
		if (strncmp(line, key, sizeof key - 1) != 0)
			continue;
		const char *v = strchr(line, ':');
		if (!v)
			continue;
		v += strspn(v + 1, " \t") + 1;
		line[strcspn(line, "\n")] = '\0';
		copy(buf, len, v);
		break;
	}
	fclose(f);
}

/* The BLAS: the file that provides dtrmv_, and OpenBLAS's configuration
 * and kernel if it is OpenBLAS (absent from the reference BLAS, so looked
 * up, not linked). */
static void blas(struct dc_provenance *pv)
{
	typedef char *(*text_fn)(void);
	void (*fn)(const char *, const char *, const char *, const int *, const double *,
	           const int *, double *, const int *) = dtrmv_;
	Dl_info info;
	void *h = NULL, *addr;
	char real[PATH_MAX];

	copy(pv->blas_library, sizeof pv->blas_library, NULL);
	pv->openblas[0] = pv->openblas_kernel[0] = '\0';
	memcpy(&addr, &fn, sizeof addr);
	if (dladdr(addr, &info) && info.dli_fname) {
		copy(pv->blas_library, sizeof pv->blas_library,
		     realpath(info.dli_fname, real) ? real : info.dli_fname);
		h = dlopen(info.dli_fname, RTLD_LAZY | RTLD_NOLOAD);
	}
	text_fn config = NULL, core = NULL;
	void *sym = dlsym(h ? h : RTLD_DEFAULT, "openblas_get_config");
	memcpy(&config, &sym, sizeof sym);
	sym = dlsym(h ? h : RTLD_DEFAULT, "openblas_get_corename");
	memcpy(&core, &sym, sizeof sym);
	if (config)
		copy(pv->openblas, sizeof pv->openblas, config());
	if (core)
		copy(pv->openblas_kernel, sizeof pv->openblas_kernel, core());
	if (h)
		dlclose(h);
}

void dc_provenance_collect(struct dc_provenance *pv, int threads)
{
	int v[3] = { 0, 0, 0 };

	memset(pv, 0, sizeof *pv);
	copy(pv->version, sizeof pv->version, dc_version());
	copy(pv->git_commit, sizeof pv->git_commit, DC_BUILD_COMMIT);
	pv->git_modified = DC_BUILD_MODIFIED;
	copy(pv->build_type, sizeof pv->build_type, DC_BUILD_TYPE);
	copy(pv->compiler, sizeof pv->compiler, DC_BUILD_COMPILER);
	copy(pv->flags, sizeof pv->flags, DC_BUILD_FLAGS);
	cholmod_version(v);
	version3(pv->cholmod, sizeof pv->cholmod, v, CHOLMOD_MAIN_VERSION, CHOLMOD_SUB_VERSION,
	         CHOLMOD_SUBSUB_VERSION);
	SuiteSparse_version(v);
	version3(pv->suitesparse, sizeof pv->suitesparse, v, SUITESPARSE_MAIN_VERSION,
	         SUITESPARSE_SUB_VERSION, SUITESPARSE_SUBSUB_VERSION);
	blas(pv);
	char ver[80] = "";   /* plgver's buffer: 80 characters */
	plgver(ver);
	copy(pv->plplot, sizeof pv->plplot, ver);
	cpu_model(pv->cpu, sizeof pv->cpu);
	char host[sizeof pv->host] = "";
	if (gethostname(host, sizeof host) != 0)
		host[0] = '\0';
	host[sizeof host - 1] = '\0';
	copy(pv->host, sizeof pv->host, host);
#ifdef _OPENMP
	pv->threads = threads > 0 ? threads : omp_get_max_threads();
#else
	pv->threads = 1;
	(void)threads;
#endif
}

void dc_provenance_build_line(const struct dc_provenance *pv, char *buf, size_t len)
{
	static const char *const mod[] = { "modified: unknown", "clean", "modified" };
	char ob[400];
	if (pv->openblas[0])
		snprintf(ob, sizeof ob, "%s (kernel %s)", pv->openblas,
		         pv->openblas_kernel[0] ? pv->openblas_kernel : unknown);
	else
		snprintf(ob, sizeof ob, "not OpenBLAS");
	snprintf(buf, len, "build: dcone %s, commit %s (%s), %s %s, flags '%s'; CHOLMOD %s, "
	         "SuiteSparse %s, BLAS %s: %s, PLplot %s", pv->version, pv->git_commit,
	         mod[pv->git_modified < 0 ? 0 : pv->git_modified ? 2 : 1], pv->compiler,
	         pv->build_type, pv->flags, pv->cholmod, pv->suitesparse, pv->blas_library, ob,
	         pv->plplot);
}

void dc_provenance_machine_line(const struct dc_provenance *pv, char *buf, size_t len)
{
	snprintf(buf, len, "machine: host %s, CPU %s, %d thread%s", pv->host, pv->cpu,
	         pv->threads, pv->threads == 1 ? "" : "s");
}

int dc_provenance_same_build(const struct dc_provenance *a, const struct dc_provenance *b)
{
	return !strcmp(a->version, b->version) && !strcmp(a->git_commit, b->git_commit) &&
	       a->git_modified == b->git_modified && !strcmp(a->build_type, b->build_type) &&
	       !strcmp(a->compiler, b->compiler) && !strcmp(a->flags, b->flags) &&
	       !strcmp(a->cholmod, b->cholmod) && !strcmp(a->suitesparse, b->suitesparse) &&
	       !strcmp(a->blas_library, b->blas_library) && !strcmp(a->openblas, b->openblas) &&
	       !strcmp(a->openblas_kernel, b->openblas_kernel) && !strcmp(a->plplot, b->plplot);
}
