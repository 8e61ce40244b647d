/* Snapshots as LAMMPS text dumps: writing and bounded reading (src/io/dump.c).
 * Errors and numbers follow the conventions of src/io (docs/architecture.md). */
#ifndef DCONE_IO_DUMP_H
#define DCONE_IO_DUMP_H

#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "io/column.h"

/*
 * One frame:
 *   ITEM: TIMESTEP            the load step
 *   ITEM: NUMBER OF ATOMS     n
 *   ITEM: BOX BOUNDS ff ff ff xlo xhi / ylo yhi / zlo zhi  [mm]
 *   ITEM: ATOMS id type x y z <extra names...>
 * then one line per particle, ids 1..n in particle order, type 1 free and
 * 2 held by the support (clamped, pinned).  OVITO and LAMMPS's read_dump
 * open these.  A run writes one file per frame,
 * DIR/snapshots/step_NNNNNN.dump (dc_snapshot_path). */

/* The box of a dump: the bounding box of the n particles x (3n), widened on
 * every side by margin [mm] (box: xlo xhi ylo yhi zlo zhi). */
void dc_dump_bounds(int n, const double *x, double margin, double box[6]);

/* Writes one frame.  fixed (n): type 2 where set (the support's mask);
 * NULL: every particle is type 1.  box NULL: dc_dump_bounds with a margin
 * of 5% of the bounding box's largest side (at least 1e-3 mm).  cols[0..ncols) each have n values. */
int dc_dump_write(const char *path, long timestep, int n, const double *x,
                  const unsigned char *fixed, const double *box,
                  const struct dc_column *cols, int ncols, char *err);
/* DC_EINVAL with a message naming name if the frame cannot be written:
 * n < 0, no positions, a column without values or a name that is not
 * dc_column_name_ok, or given twice, or one of id type x y z. */
int dc_dump_check_frame(const char *name, int n, const double *x,
                        const struct dc_column *cols, int ncols, char *err);
/* The same frame appended to an open stream (several frames make a
 * multi-frame dump); name is used in messages. */
int dc_dump_fwrite(FILE *f, const char *name, long timestep, int n,
                   const double *x, const unsigned char *fixed,
                   const double *box, const struct dc_column *cols, int ncols,
                   char *err);

/* "DIR/snapshots/step_000120.dump" for step 120 (at least six digits, so
 * the names sort by step up to step 999999).  DC_EINVAL if it does not fit
 * in len bytes. */
int dc_snapshot_path(char *buf, size_t len, const char *dir, int step, char *err);
/* The positions x (3n) of step's snapshot in DIR, read with the limits
 * below: n atoms, coordinates within max_coord [mm] (dc_dump_coord_max),
 * ITEM: TIMESTEP equal to step (the file name's); DC_EIO if not. */
int dc_snapshot_read(const char *dir, int step, int n, double max_coord, double *x,
                     char *err);

/* One frame read back from a LAMMPS text dump. */
struct dc_dump_frame {
	long timestep;
	int n;                 /* atoms */
	double box[6];         /* xlo xhi ylo yhi zlo zhi (the box itself, also
	                          for a triclinic box, not its bounding box) */
	double tilt[3];        /* xy xz yz; 0 unless triclinic */
	int triclinic;
	char bounds[16];       /* boundary flags as written, e.g. "ff ff ff" */
	int *id;               /* n, ascending */
	int *type;             /* n, NULL if the dump has no type column */
	double *x;             /* 3n, row i is the atom id[i] */
	int ncol;              /* other columns, in file order */
	char **name;           /* ncol */
	double *v;             /* ncol * n: column c of atom i at v[c * n + i] */
};

/* Reads every frame of a LAMMPS text dump (as written by dc_dump_write or
 * by LAMMPS's dump atom/custom): columns are found by name in the ITEM:
 * ATOMS line, in any order; atoms are sorted by id (a dump without an id
 * column keeps file order and gets ids 1..n).  Coordinates come from x y z,
 * else xu yu zu, else the scaled xs ys zs or xsu ysu zsu (converted with the
 * box, triclinic too).  The columns not used for id, type and coordinates
 * go to name/v and must be numeric.  *frames (free with dc_dump_frames_free)
 * gets *nframes frames. */
int dc_dump_read(const char *path, struct dc_dump_frame **frames, int *nframes,
                 char *err);
/* Reads the next frame from f; *got = 0 (and DC_OK) at the end of the
 * file.  *line counts the lines read so far (for messages; start at 0). */
int dc_dump_fread(FILE *f, const char *name, long *line,
                  struct dc_dump_frame *fr, int *got, char *err);

/* What a dump may hold (docs/output.md, "Limits of the readers").  Every
 * reader refuses a line longer than DC_DUMP_HEAD_MAX bytes before ITEM:
 * ATOMS and DC_DUMP_COLUMN_MAX bytes per column of ITEM: ATOMS after it, a
 * NUMBER OF ATOMS that the rest of a regular file cannot hold (an atom
 * line takes at least 2 bytes per column), and coordinates that are not
 * finite; memory grows with the atom lines read, not with the number a
 * header announces.  On top of that, from what the caller knows: */
enum { DC_DUMP_HEAD_MAX = 65536, DC_DUMP_COLUMN_MAX = 80 };
struct dc_dump_limits {
	int n;              /* atoms every frame must hold; < 0: any */
	double max_coord;   /* largest |x|, |y|, |z| accepted [mm]; 0: any finite */
	long timestep;      /* the ITEM: TIMESTEP every frame must have; < 0: any */
};
/* The coordinate bound of a sheet of radius R_p [mm]: a million times its
 * radius.  A sheet's particles stay within a few R_p of the origin; the
 * bound only keeps absurd values (1e300) out, whose squares and products
 * in the energies would overflow to inf and NaN. */
static inline double dc_dump_coord_max(double R_p) { return 1e6 * R_p; }
/* dc_dump_read within lim (NULL: only the bounds every reader has). */
int dc_dump_read_limited(const char *path, const struct dc_dump_limits *lim,
                         struct dc_dump_frame **frames, int *nframes, char *err);
void dc_dump_frame_free(struct dc_dump_frame *fr);
void dc_dump_frames_free(struct dc_dump_frame *frames, int nframes);

#endif /* DCONE_IO_DUMP_H */
