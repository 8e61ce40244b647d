/* Snapshots as VTK files (src/io/vtu.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_VTU_H
#define DCONE_IO_VTU_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "io/column.h"

/*
 * A snapshot as a VTK XML UnstructuredGrid in ASCII (.vtu), which ParaView
 * and VTK open: the particles' positions [mm] as Points, the lattice's
 * triangles (dc_sheet_triangles) as cells of type VTK_TRIANGLE, and as
 * point data id, type (1 free, 2 held by the support), z and the dump's
 * columns, each value written with %.17g (the dump's digits); FieldData
 * TimeValue (eps) and step.  A run writes DIR/vtk/step_NNNNNN.vtu next to every snapshot
 * and DIR/vtk/series.pvd, the ParaView collection of them with eps as
 * time, rewritten with every new one. */
static const char dc_vtk_dir[] = "vtk";           /* DIR/vtk/ */
static const char dc_vtk_series[] = "series.pvd"; /* DIR/vtk/series.pvd */

struct dc_vtu_frame {
	int step;                       /* the load step */
	double eps;                     /* its packing parameter (TimeValue) */
	int n;                          /* particles */
	const double *x;                /* 3n positions [mm] */
	const unsigned char *fixed;     /* n: the particles the support holds, NULL: none */
	int ntri;                       /* triangles */
	const int *tri;                 /* 3 ntri particle indices */
	const struct dc_column *cols;   /* point data, n values each */
	int ncols;
};

/* Writes fr to path (atomically) or to an open stream (name for
 * messages).  DC_EINVAL for a frame dc_dump_check_frame refuses, a
 * triangle's vertex out of range or a column name holding < > or &. */
int dc_vtu_write(const char *path, const struct dc_vtu_frame *fr, char *err);
int dc_vtu_fwrite(FILE *f, const char *name, const struct dc_vtu_frame *fr, char *err);
/* "DIR/vtk/step_000120.vtu" for step 120 (as dc_snapshot_path). */
int dc_vtu_path(char *buf, size_t len, const char *dir, int step, char *err);
/* Writes the ParaView collection path (atomically): one DataSet a step,
 * file step_NNNNNN.vtu (relative to path's directory), timestep eps[k]. */
int dc_pvd_write(const char *path, const int *steps, const double *eps, int n, char *err);

#endif /* DCONE_IO_VTU_H */
