/* Snapshots as VTK XML unstructured grids (.vtu: the sheet's particles and
 * the lattice's triangles, with the per-particle columns of the dump as
 * point data) and the ParaView collection (.pvd) that lists them with
 * eps as time.  ASCII, numbers with %.17g as in the dumps, so a .vtu holds
 * exactly the dump's values (docs/output.md, "VTK files"). */
#include <string.h>

#include "io/atomic.h"
#include "io/dump.h"
#include "io/vtu.h"

/* Values per line of an ASCII DataArray. */
enum { PER_LINE = 6 };

static int check_vtu(const char *name, const struct dc_vtu_frame *fr, char *err)
{
	int rc = dc_dump_check_frame(name, fr->n, fr->x, fr->cols, fr->ncols, err);
	if (rc != DC_OK)
		return rc;
	if (fr->ntri < 0 || (fr->ntri > 0 && !fr->tri)) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: %d triangles but no vertices", name,
			         fr->ntri);
		return DC_EINVAL;
	}
	for (long k = 0; k < 3L * fr->ntri; k++)
		if (fr->tri[k] < 0 || fr->tri[k] >= fr->n) {
			if (err)
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: triangle %ld has vertex %d, not "
				         "one of the %d particles", name, k / 3 + 1, fr->tri[k], fr->n);
			return DC_EINVAL;
		}
	for (int c = 0; c < fr->ncols; c++)
		if (strpbrk(fr->cols[c].name, "<>&")) {
			if (err)
			if (err)
				snprintf(err, DC_ERRLEN, "cannot write %s: column name '%s' holds one of "
				         "< > & (not allowed in an XML attribute here)", name, fr->cols[c].name);
			return DC_EINVAL;
		}
	return DC_OK;
}

/* The end of value i of count in an ASCII DataArray: a space, or a newline
 * after every PER_LINE values and after the last. */
static int sep(FILE *f, long i, long count)
{
	return fputc((i + 1) % PER_LINE == 0 || i + 1 == count ? '\n' : ' ', f) == EOF ? -1 : 0;
}

/* One DataArray of doubles: v[i * stride] for i < count, in tuples of
 * ncomp. */
static int put_array(FILE *f, const char *name, int ncomp, const double *v, long stride,
                     long count)
{
	if (fprintf(f, "        <DataArray type=\"Float64\" Name=\"%s\"", name) < 0 ||
	    (ncomp > 1 && fprintf(f, " NumberOfComponents=\"%d\"", ncomp) < 0) ||
	    fputs(" format=\"ascii\">\n", f) == EOF)
		return -1;
	for (long i = 0; i < count; i++)
		if (fprintf(f, "%.17g", v[i * stride]) < 0 || sep(f, i, count) < 0)
			return -1;
	return fputs("        </DataArray>\n", f) == EOF ? -1 : 0;
}

/* The integer arrays: value i of each. */
enum int_array { IA_ID, IA_TYPE, IA_CONN, IA_OFFSETS, IA_CELLTYPES };

static long long int_value(const struct dc_vtu_frame *fr, enum int_array what, long i)
{
	switch (what) {
	case IA_ID: return i + 1;
	case IA_TYPE: return fr->fixed && fr->fixed[i] ? 2 : 1;
	case IA_CONN: return fr->tri[i];
	case IA_OFFSETS: return 3 * (i + 1);
	case IA_CELLTYPES: return 5;   /* VTK_TRIANGLE */
	}
	return 0;
}

static int put_ints(FILE *f, const char *type, const char *name,
                    const struct dc_vtu_frame *fr, enum int_array what, long count)
{
	if (fprintf(f, "        <DataArray type=\"%s\" Name=\"%s\" format=\"ascii\">\n", type,
	            name) < 0)
		return -1;
	for (long i = 0; i < count; i++)
		if (fprintf(f, "%lld", int_value(fr, what, i)) < 0 || sep(f, i, count) < 0)
			return -1;
	return fputs("        </DataArray>\n", f) == EOF ? -1 : 0;
}

int dc_vtu_fwrite(FILE *f, const char *name, const struct dc_vtu_frame *fr, char *err)
{
	int rc = check_vtu(name, fr, err);
	if (rc != DC_OK)
		return rc;
	int bad =
	    fputs("<?xml version=\"1.0\"?>\n"
	          "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
	          "header_type=\"UInt64\">\n"
	          "  <UnstructuredGrid>\n"
	          "    <FieldData>\n", f) == EOF ||
	    fprintf(f, "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
	            "format=\"ascii\">%.17g</DataArray>\n"
	            "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" "
	            "format=\"ascii\">%d</DataArray>\n"
	            "    </FieldData>\n"
	            "    <Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n"
	            "      <PointData Scalars=\"z\">\n", fr->eps, fr->step, fr->n, fr->ntri) < 0 ||
	    put_ints(f, "Int64", "id", fr, IA_ID, fr->n) < 0 ||
	    put_ints(f, "Int32", "type", fr, IA_TYPE, fr->n) < 0 ||
	    /* z also as a point array of its own: ParaView colours by one */
	    put_array(f, "z", 1, fr->x + 2, 3, fr->n) < 0;
	for (int c = 0; !bad && c < fr->ncols; c++)
		bad = put_array(f, fr->cols[c].name, 1, fr->cols[c].v, 1, fr->n) < 0;
	bad = bad || fputs("      </PointData>\n      <Points>\n", f) == EOF ||
	      put_array(f, "position", 3, fr->x, 1, 3L * fr->n) < 0 ||
	      fputs("      </Points>\n      <Cells>\n", f) == EOF ||
	      put_ints(f, "Int64", "connectivity", fr, IA_CONN, 3L * fr->ntri) < 0 ||
	      put_ints(f, "Int64", "offsets", fr, IA_OFFSETS, fr->ntri) < 0 ||
	      put_ints(f, "UInt8", "types", fr, IA_CELLTYPES, fr->ntri) < 0 ||
	      fputs("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n", f) == EOF;
	return bad ? dc_io_errno(err, "cannot write", name) : DC_OK;
}

static int write_vtu(FILE *f, const char *path, void *ctx, char *err)
{
	return dc_vtu_fwrite(f, path, ctx, err);
}

int dc_vtu_write(const char *path, const struct dc_vtu_frame *fr, char *err)
{
	int rc = check_vtu(path, fr, err);
	if (rc != DC_OK)
		return rc;
	return dc_atomic_write(path, write_vtu, (void *)fr, err);
}

int dc_vtu_path(char *buf, size_t len, const char *dir, int step, char *err)
{
	if (step < 0) {
		if (err)
			snprintf(err, DC_ERRLEN, "VTK file of step %d: steps start at 0", step);
		return DC_EINVAL;
	}
	int w = snprintf(buf, len, "%s/%s/step_%06d.vtu", dir, dc_vtk_dir, step);
	if (w < 0 || (size_t)w >= len) {
		if (err)
			snprintf(err, DC_ERRLEN, "VTK file path %.300s/%s/step_%06d.vtu is longer than %zu "
			         "bytes", dir, dc_vtk_dir, step, len ? len - 1 : 0);
		return DC_EINVAL;
	}
	return DC_OK;
}

struct pvd_ctx {
	const int *steps;
	const double *eps;
	int n;
};

static int write_pvd(FILE *f, const char *path, void *ctx, char *err)
{
	const struct pvd_ctx *c = ctx;
	int bad = fputs("<?xml version=\"1.0\"?>\n"
	                "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
	                "  <Collection>\n", f) == EOF;
	for (int k = 0; !bad && k < c->n; k++)
		bad = fprintf(f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" "
		              "file=\"step_%06d.vtu\"/>\n", c->eps[k], c->steps[k]) < 0;
	bad = bad || fputs("  </Collection>\n</VTKFile>\n", f) == EOF;
	return bad ? dc_io_errno(err, "cannot write", path) : DC_OK;
}

int dc_pvd_write(const char *path, const int *steps, const double *eps, int n, char *err)
{
	if (n < 0 || (n > 0 && (!steps || !eps))) {
		if (err)
			snprintf(err, DC_ERRLEN, "cannot write %s: %d data sets but no steps", path, n);
		return DC_EINVAL;
	}
	struct pvd_ctx c = { steps, eps, n };
	return dc_atomic_write(path, write_pvd, &c, err);
}
