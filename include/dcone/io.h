/* The run directory's files: atomic writes, steps.csv, LAMMPS text dumps
 * (snapshots), the binary checkpoint and log.txt.  Every file format of
 * dcone lives in src/io (one file per format); docs/output.md describes the
 * run directory for users.
 *
 * Every function that can fail returns an enum dc_status and fills err
 * (DC_ERRLEN bytes, may be NULL) with one line naming the file and what is
 * wrong: I/O failures are DC_EIO with the path and strerror(errno), a file
 * whose contents are wrong is DC_EIO with the path and line (text) or byte
 * offset (binary), bad arguments are DC_EINVAL.
 *
 * Numbers in text files are written with %.17g (doubles) or %d (integers),
 * which round-trips every finite double exactly, so a resumed run's files
 * can be compared byte for byte with an uninterrupted run's.  The text
 * files assume the C locale (decimal point '.'). */
#ifndef DCONE_IO_H
#define DCONE_IO_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>

#include "dcone/dcone.h"
#include "dcone/experiment.h"
#include "dcone/observe.h"

/* ---- atomic writes -------------------------------------------------------
 * A file is written to PATH.tmp, flushed, fsync'ed, closed and renamed onto
 * PATH (then PATH's directory is fsync'ed), so PATH always holds either its
 * old contents or the complete new ones, never half a file.  On any failure
 * PATH.tmp is removed and PATH is left as it was.  (A process killed while
 * writing can leave a stale PATH.tmp behind; the next write replaces it.)
 * Every writer in this header goes through dc_atomic_write. */

/* Writes the contents of the file to f; path is the target (for messages).
 * Returns DC_OK or an error code with err filled. */
typedef int (*dc_write_fn)(FILE *f, const char *path, void *ctx, char *err);

int dc_atomic_write(const char *path, dc_write_fn fn, void *ctx, char *err);

/* Writes len bytes of data to path atomically (e.g. a JSON text). */
int dc_atomic_write_data(const char *path, const void *data, size_t len,
                         char *err);

/* fsync of the directory holding path, so that a rename onto path is
 * durable.  File systems that cannot sync a directory (EINVAL) are let
 * pass. */
int dc_io_sync_parent(const char *path, char *err);

/* Fills err with "<what> <path>: <strerror(errno)>" and returns DC_EIO:
 * the one wording of every I/O failure. */
int dc_io_errno(char *err, const char *what, const char *path);

/* Creates directory path (mode 0777 & ~umask); an existing directory is
 * fine.  Does not create parents. */
int dc_io_mkdir(const char *path, char *err);
/* The same with every missing parent (mkdir -p). */
int dc_io_mkdirs(const char *path, char *err);

/* 1 if directory dir has an entry other than . and .., 0 if not, -1 (errno
 * set) if it cannot be read. */
int dc_io_dir_has_entries(const char *dir);
/* The same, not counting an entry named except (NULL: none). */
int dc_io_dir_has_entries_but(const char *dir, const char *except);

/* Reads the whole file path into *buf (malloc'd, free(); NUL-terminated
 * past *len).  A file of more than max bytes is DC_EIO ("larger than"). */
int dc_io_read_file(const char *path, size_t max, unsigned char **buf, size_t *len, char *err);

/* ---- a directory dcone writes into (src/io/outdir.c) -----------------------
 * The lock: DIR/NAME (run.lock for a run directory, point.lock for a point
 * of a sweep), held with flock(LOCK_EX) on an open descriptor, so it goes
 * with the process however it ends (exit, a signal, SIGKILL) and is never
 * stale; the holder writes its pid into the file for the message of the
 * next one.  The file itself stays. */
enum { DC_LOCK_FAIL, DC_LOCK_WAIT };
static const char dc_run_lock[] = "run.lock";   /* the lock of a run directory */

/* Takes DIR/name (dir must exist).  DC_LOCK_FAIL: if another process holds
 * it, DC_EBUSY with "DIR is in use by another dcone run (pid N)".
 * DC_LOCK_WAIT: waits until it is free, or DC_EINTR once *stop (may be
 * NULL) is set.  *fd gets the descriptor (close it to release the lock);
 * -1 if dir is not writable and holds no lock file (no process can hold
 * one there then). */
int dc_dirlock_take(const char *dir, const char *name, int how, const atomic_int *stop,
                    int *fd, char *err);
/* 1 if another process holds DIR/name now, 0 if not or if it does not
 * exist (or cannot be opened). */
int dc_dirlock_held(const char *dir, const char *name);

/* The names dcone writes in one directory: "PREFIX" exactly (digits 0), or
 * PREFIX, one or more digits, SUFFIX (digits 1); either with ".tmp" after
 * it (an atomic write's temporary file). */
struct dc_out_name {
	const char *prefix, *suffix;
	int digits;
};

/* A file or directory found in a directory being cleared that dcone did
 * not write, and that is left alone (path relative to the top directory). */
typedef void (*dc_kept_fn)(void *ctx, const char *path);

/* Removes from DIR/SUB (SUB NULL or "": DIR itself) the entries that match
 * one of names[nnames] and are files or symbolic links (a link is removed
 * as a link, never followed); others are left and passed to kept (may be
 * NULL), except those named in skip (NULL-terminated, may be NULL: what the
 * caller handles itself).  DIR/SUB is opened without following a symbolic
 * link: a SUB that is one is an error (DC_EINVAL), and nothing is removed.
 * An absent DIR/SUB is fine.  If SUB is left empty it is removed. */
int dc_out_clear(const char *dir, const char *sub, const struct dc_out_name *names,
                 int nnames, const char *const *skip, dc_kept_fn kept, void *ctx,
                 char *err);

/* DC_EINVAL with a message if DIR/SUB is a symbolic link (what dc_out_clear
 * refuses), else DC_OK (also if it does not exist). */
int dc_out_check_not_link(const char *dir, const char *sub, char *err);

/* 1 if dir holds a run (case.ini, checkpoint.bin, run.lock, snapshots/ or
 * log.txt: what a run writes and an analysis never does) and *what gets
 * the name found; 0 if not. */
int dc_out_is_rundir(const char *dir, const char **what);


/* ---- input files ---------------------------------------------------------
 * Every reader of a file dcone takes as input (dumps, snapshots, the
 * checkpoint, steps.csv, cones.csv, CSV tables) opens it with
 * dc_io_open_input and reads text lines with dc_io_read_line, so that what
 * it reads is bounded by what the file can hold: a device (/dev/zero), a
 * FIFO or a directory is refused at once, and a line longer than its
 * format allows ends the read (docs/output.md, "Limits of the readers"). */

/* Opens path for reading ("rb") if it is a regular file (following
 * symlinks), without blocking on a FIFO; *size (may be NULL) gets its
 * size in bytes.  Else DC_EIO: "PATH is not a regular file (it is a
 * character device)", or the open's errno. */
int dc_io_open_input(const char *path, FILE **f, long long *size, char *err);

/* Reads the next line of f, without its '\n', into *buf (malloc'd, grown
 * as needed, NUL-terminated; *cap its size), *len its length.  Returns 1,
 * 0 at the end of the file, or minus an error code with err filled (path
 * and line, from 1, name the place): a line longer than max bytes ("PATH
 * line L is longer than MAX bytes", the rest of it left unread), a NUL
 * byte, a read error. */
int dc_io_read_line(FILE *f, const char *path, long line, size_t max, char **buf,
                    size_t *cap, size_t *len, char *err);

/* ---- named columns -------------------------------------------------------
 * An extra column of a table: steps.csv's further per-step quantities, or a
 * snapshot's per-particle quantities.  v has one value per row (per step,
 * per particle).  Names are non-empty and contain no whitespace, commas or
 * quotes. */
struct dc_column {
	const char *name;
	const double *v;
};

/* 1 if name is usable as a column name (the rule above), else 0. */
int dc_column_name_ok(const char *name);

/* ---- steps.csv -----------------------------------------------------------
 * One header line, then one line per load step.  The columns are those of
 * dc_step_columns() in table order, except that the caller's extra columns
 * are inserted before the trailing ones (only "seconds", the wall time,
 * which differs from run to run, so comparisons can cut the last column).
 * A new per-step quantity is added either as a field of struct dc_step and
 * one row of the table in src/io/steps_csv.c (it then also goes into
 * checkpoints), or as an extra column the caller passes. */

enum dc_col_type { DC_COL_INT, DC_COL_DOUBLE };

struct dc_step_column {
	const char *name;      /* header name */
	const char *unit;      /* "mm", "N", ...; "" for a pure number */
	const char *doc;       /* one line for docs and help */
	enum dc_col_type type; /* int or double field */
	size_t offset;         /* offsetof(struct dc_step, field) */
	int trailing;          /* 1: written after the extra columns */
	int optional;          /* 1: a file without it reads as NAN (added later) */
};

/* The columns of struct dc_step, in file order; *ncol gets their count. */
const struct dc_step_column *dc_step_columns(int *ncol);

int dc_steps_csv_write(const char *path, const struct dc_step *rows, int nrows,
                       const struct dc_column *extra, int nextra, char *err);
/* The same text to an open stream (name is used in messages). */
int dc_steps_csv_fwrite(FILE *f, const char *name, const struct dc_step *rows,
                        int nrows, const struct dc_column *extra, int nextra,
                        char *err);

/* Columns of a steps.csv that are not fields of struct dc_step. */
struct dc_steps_extra {
	int ncol;
	char **name;           /* ncol */
	double *v;             /* ncol * nrows: column c of row r at v[c * nrows + r] */
};

/* The bounds of the CSV readers (steps.csv, cones.csv): a header line of
 * at most DC_CSV_HEADER_MAX bytes, and DC_CSV_FIELD_MAX bytes per column
 * of a data line (the longest number %.17g writes, '-2.2250738585072014e-308',
 * is 24 characters; 32 leaves room for a comma and padding). */
enum { DC_CSV_HEADER_MAX = 65536, DC_CSV_FIELD_MAX = 32 };
/* The most bytes a run's steps.csv (its dc_step columns and the
 * DC_OBS_NCOL observables) and cones.csv (DC_OBS_CONE_CAP arcs a step, 9
 * fields each) of max_rows steps hold within those bounds. */
unsigned long long dc_steps_csv_max_bytes(int max_rows);
unsigned long long dc_cones_csv_max_bytes(int max_rows);

/* Reads a steps.csv: the header must name every column of
 * dc_step_columns() exactly once (in any order); every line must have as
 * many fields as the header, each a number (an integer for the int
 * columns), and there are at most max_rows lines (< 0: any number; a
 * run's steps.csv holds at most steps + 1).  *rows (malloc'd, free()) gets
 * *nrows rows.  Other columns go to *extra if extra is not NULL (free with
 * dc_steps_extra_free), and are otherwise skipped.  Errors name the file,
 * line and column. */
int dc_steps_csv_read(const char *path, int max_rows, struct dc_step **rows, int *nrows,
                      struct dc_steps_extra *extra, char *err);
void dc_steps_extra_free(struct dc_steps_extra *e);

/* ---- snapshots: LAMMPS text dumps ----------------------------------------
 * One frame:
 *   ITEM: TIMESTEP            the load step
 *   ITEM: NUMBER OF ATOMS     n
 *   ITEM: BOX BOUNDS ff ff ff xlo xhi / ylo yhi / zlo zhi  [mm]
 *   ITEM: ATOMS id type x y z <extra names...>
 * then one line per particle, ids 1..n in particle order, type 1 free and
 * 2 clamped.  OVITO and LAMMPS's read_dump open these.  A run writes one
 * file per frame, DIR/snapshots/step_NNNNNN.dump (dc_snapshot_path). */

/* The box of a dump: the bounding box of the n particles x (3n), widened on
 * every side by margin [mm] (box: xlo xhi ylo yhi zlo zhi). */
void dc_dump_bounds(int n, const double *x, double margin, double box[6]);

/* Writes one frame.  clamped (n) NULL: every particle is type 1.  box NULL:
 * dc_dump_bounds with a margin of 5% of the bounding box's largest side (at
 * least 1e-3 mm).  cols[0..ncols) each have n values. */
int dc_dump_write(const char *path, long timestep, int n, const double *x,
                  const unsigned char *clamped, const double *box,
                  const struct dc_column *cols, int ncols, char *err);
/* DC_EINVAL with a message naming name if the frame cannot be written:
 * n < 0, no positions, a column without values or a name that is not
 * dc_column_name_ok, or given twice, or one of id type x y z. */
int dc_dump_check_frame(const char *name, int n, const double *x,
                        const struct dc_column *cols, int ncols, char *err);
/* The same frame appended to an open stream (several frames make a
 * multi-frame dump); name is used in messages. */
int dc_dump_fwrite(FILE *f, const char *name, long timestep, int n,
                   const double *x, const unsigned char *clamped,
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

/* ---- snapshots as VTK files (src/io/vtu.c) --------------------------------
 * A snapshot as a VTK XML UnstructuredGrid in ASCII (.vtu), which ParaView
 * and VTK open: the particles' positions [mm] as Points, the lattice's
 * triangles (dc_sheet_triangles) as cells of type VTK_TRIANGLE, and as
 * point data id, type (1 free, 2 clamped), z and the dump's columns, each
 * value written with %.17g (the dump's digits); FieldData TimeValue (eps)
 * and step.  A run writes DIR/vtk/step_NNNNNN.vtu next to every snapshot
 * and DIR/vtk/series.pvd, the ParaView collection of them with eps as
 * time, rewritten with every new one. */
static const char dc_vtk_dir[] = "vtk";           /* DIR/vtk/ */
static const char dc_vtk_series[] = "series.pvd"; /* DIR/vtk/series.pvd */

struct dc_vtu_frame {
	int step;                       /* the load step */
	double eps;                     /* its packing parameter (TimeValue) */
	int n;                          /* particles */
	const double *x;                /* 3n positions [mm] */
	const unsigned char *clamped;   /* n, NULL: none */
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

/* ---- checkpoint ----------------------------------------------------------
 * A binary file (native byte order, which the header records) holding what
 * --resume needs to continue a run bit-identically:
 *   header:  "DCONECKP", format version (u32), byte-order mark 0x01020304
 *            (u32), payload length in bytes (u64)
 *   payload: n (i32), next_step (i32), d, d_prev (f64), the parameter
 *            fingerprint (u32 length + bytes), the step-column signature
 *            (u32 length + bytes, "step:i,eps:d,..."), nrows (i32), the rows
 *            (each column of dc_step_columns() as i32 or f64), x (3n f64),
 *            x_prev (3n f64), md_step (u64), has_v (i32, 0 or 1), and if
 *            has_v (protocol = damped) v (3n f64) and f (3n f64), then
 *            ncopy (u32) copies of files, each its name (u32 length +
 *            bytes) and its contents (u64 length + bytes)
 *   trailer: FNV-1a 64 (u64) of every byte before it.
 * Doubles are stored raw, so restoring is bit-exact.  Version 2 added the MD
 * state (and steps.csv's E_kin and time), version 3 the copies (a run
 * directory's steps.csv and cones.csv as they were when the step was
 * committed); older files are refused. */
enum { DC_CHECKPOINT_VERSION = 3 };

/* A file the checkpoint holds a copy of: its name and contents. */
struct dc_checkpoint_copy {
	char *name;
	unsigned char *data;
	size_t len;
};

/* st->x and st->x_prev have 3n values each, st->v and st->f too unless
 * st->v is NULL; fingerprint (NULL: "") is any
 * string that identifies the resolved parameters. */
int dc_checkpoint_write(const char *path, const struct dc_exp_state *st, int n,
                        const struct dc_step *rows, int nrows,
                        const char *fingerprint, char *err);
/* The same with copies of files (copy[ncopy], not modified). */
int dc_checkpoint_write_copies(const char *path, const struct dc_exp_state *st, int n,
                               const struct dc_step *rows, int nrows, const char *fingerprint,
                               const struct dc_checkpoint_copy *copy, int ncopy, char *err);

struct dc_checkpoint {
	int n;
	struct dc_exp_state st;  /* st.x, st.x_prev, st.v, st.f point into x,
	                            x_prev, v, f */
	double *x, *x_prev;      /* 3n each */
	double *v, *f;           /* 3n each, NULL unless the state had them */
	struct dc_step *rows;    /* nrows */
	int nrows;
	char *fingerprint;       /* NUL-terminated */
	struct dc_checkpoint_copy *copy;  /* ncopy */
	int ncopy;
};

/* Reads and validates a checkpoint: a regular file, truncation, magic,
 * version, byte order, checksum (DC_EIO), then, if n_expected >= 0, the
 * particle count, if max_rows >= 0 the number of step rows (at most
 * max_rows: the run's steps + 1), and, if fingerprint is not NULL, the
 * parameter fingerprint (DC_EINVAL, the message shows where the two first
 * differ).  With n_expected and max_rows given, a file larger than such a
 * checkpoint can be is refused from its size, before it is read.  On
 * success *ck owns its arrays (free with dc_checkpoint_free); on failure
 * *ck holds nothing. */
int dc_checkpoint_read(const char *path, int n_expected, int max_rows,
                       const char *fingerprint, struct dc_checkpoint *ck, char *err);
void dc_checkpoint_free(struct dc_checkpoint *ck);

/* ---- log.txt -------------------------------------------------------------
 * A log sink: DIR/log.txt opened for appending, line-buffered, one
 * timestamped line per message line:
 *   2026-12-15T03:40:00Z message
 * (UTC, seconds).  Not written atomically: it only ever grows by whole
 * lines. */
struct dc_log;

int dc_log_open(struct dc_log **log, const char *dir, char *err);
/* Also copies every line to f (e.g. stderr); NULL stops that. */
void dc_log_echo(struct dc_log *log, FILE *f);
/* Writes the message (a trailing newline is optional; each line of a
 * multi-line message gets its own timestamp).  log NULL: does nothing.
 * Returns DC_OK, or DC_EIO with the reason in dc_log_errmsg. */
int dc_log_printf(struct dc_log *log, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
const char *dc_log_errmsg(const struct dc_log *log);
/* Closes the log (NULL is fine); DC_EIO if the last writes failed. */
int dc_log_close(struct dc_log *log, char *err);


/* ---- observables: cones.csv, events.csv, summary.json, profiles ----------
 * src/io/observables.c; docs/output.md describes every column.
 *
 * cones.csv: one line per lifted arc per recorded step,
 *   step,eps,index,centre,half_angle,major,lift,lo,hi
 * (angles [rad] about the ring axis, lift [mm], major 1 or 0), %.17g. */
int dc_cones_csv_write(const char *path, const struct dc_obs_series *s, char *err);

struct dc_cone_row {
	int step, index;
	double eps;
	struct dc_cone c;
};
/* Reads a cones.csv back (exactly: %.17g round-trips); *rows malloc'd.  At
 * most max_rows lines (< 0: any number): a run of S steps has at most
 * S * DC_OBS_CONE_CAP. */
int dc_cones_csv_read(const char *path, int max_rows, struct dc_cone_row **rows, int *nrows,
                      char *err);

/* events.csv: one line per change of n_cones,
 *   step,eps,force_before,force_after,n_before,n_cones,n_new,centre,theta_c */
int dc_events_csv_write(const char *path, const struct dc_event *ev, int nev, char *err);

/* The convergence verdict of a run, from its rows. */
struct dc_run_verdict {
	int steps, converged_steps, all_converged;
	int unstable_steps;       /* steps whose final Hessian was not positive definite */
	long total_iterations;
	double wall_seconds;      /* sum of the steps' seconds */
	/* a hold (damped protocol): the first row whose clamp height equals the
	 * previous row's while its time is later; hold_step -1 when none */
	int hold_step;
	double hold_eps, hold_time;       /* eps of the held clamp, the hold's length [ms] */
	double hold_F_before, hold_F_after;  /* force at the hold's start and end [N] */
	double hold_change;               /* (after - before) / |before| */
};
void dc_run_verdict_from_rows(const struct dc_step *rows, int nrows,
                              struct dc_run_verdict *v);

/* summary.json: the summary's numbers (NAN and unknown counts as null), the
 * events, (v not NULL) the verdict and the hold ("hold": null without
 * one), and (pv not NULL) the "provenance" object; atomic. */
struct dc_provenance;
int dc_summary_json_write(const char *path, const struct dc_summary *s,
                          const struct dc_event *ev, int nev,
                          const struct dc_run_verdict *v, const struct dc_provenance *pv,
                          char *err);

/* profiles/circ_step_NNNNNN.csv (phi,z) and radial_step_NNNNNN.csv
 * (r,z_k0,...): z holds nray columns of nr values, column-major. */
int dc_profile_circ_write(const char *path, int nphi, const double *phi,
                          const double *z, char *err);
int dc_profile_radial_write(const char *path, int nr, const double *r, int nray,
                            const double *z, char *err);

/* ---- CSV tables ----------------------------------------------------------
 * A comma-separated table with a header line (sweep.csv): fields as text,
 * RFC 4180 quoting ("a, b" and "" for a quote), \n or \r\n line ends.  Every
 * line must have as many fields as the header, and a record (with its
 * quoted line breaks) holds at most DC_CSV_RECORD_MAX bytes. */
enum { DC_CSV_RECORD_MAX = 1 << 20 };
struct dc_csv_table {
	int ncol, nrow;
	char **name;           /* ncol */
	char **cell;           /* nrow * ncol, row-major: row r, column c at r * ncol + c */
};
int dc_csv_table_read(const char *path, struct dc_csv_table *t, char *err);
void dc_csv_table_free(struct dc_csv_table *t);
/* Index of the column name, or -1. */
int dc_csv_table_column(const struct dc_csv_table *t, const char *name);

/* ---- figures (src/io/plot.c, PLplot's cairo devices) ----------------------
 * Each function writes one figure atomically, as PNG, PDF or SVG by the
 * extension of its path (.png, .pdf, .svg; anything else: PNG).  PLplot
 * prints nothing and its fatal errors come back as DC_EIO with the message,
 * not as an exit.  Every axis has its own tick labels (a log axis at the
 * decades, and at 2 and 5 or at every digit, or on a linear grid of nice
 * values, when it spans few decades); labels give units. */
/* The tick values of an axis from lo to hi (values, lo < hi, > 0 if
 * logscale), at most cap of them; returns their count. */
int dc_plot_axis_ticks(double lo, double hi, int logscale, double *t, int cap);
enum dc_plot_format { DC_PLOT_PNG, DC_PLOT_PDF, DC_PLOT_SVG, DC_PLOT_NFORMAT };
/* "png", "pdf", "svg". */
const char *dc_plot_format_name(enum dc_plot_format f);
/* The format named by name ("png", "pdf", "svg"); -1 for any other. */
int dc_plot_format_parse(const char *name);
/* The format of a path by its extension (PNG unless .pdf or .svg). */
enum dc_plot_format dc_plot_format_of(const char *path);

struct dc_plot_series {
	int n;
	const double *eps, *force;                        /* n each; may hold NAN */
	int nterm;                                        /* energy curves (at most DC_NTERMS) */
	const double *E[DC_NTERMS];                       /* n each, or NULL: no curve */
	const char *E_legend[DC_NTERMS];                  /* each curve's legend */
	int nev;
	const double *ev_eps, *ev_force;                  /* nev: the events (eps, force after) */
	const int *ev_n_before, *ev_n_after;              /* nev: cones before and after, or NULL */
	double F_c, eps_c;                                /* the critical force [N] at eps_c,
	                                                     NAN: no cone */
};
/* force.png: F against eps, F_c marked and labelled, each event a numbered
 * dashed line, explained in a legend beside the axes. */
int dc_plot_force(const char *path, const struct dc_plot_series *s, char *err);
/* energy.png: stretching, bending and contact energy on a log axis. */
int dc_plot_energy(const char *path, const struct dc_plot_series *s, char *err);

/* A state of the sheet for a top view: particles at (x, y), coloured by c. */
struct dc_plot_state {
	const char *label;        /* "wrinkles, step 12, eps = 0.06" */
	int n;
	const double *x;          /* 3n */
	const double *c;          /* n */
	int nphi;
	const double *phi, *z;    /* circumferential profile */
	int ncone;
	const double *cone_centre, *cone_half;   /* ncone: the major cones' centres and
	                                            half-angles about the ring axis [rad] */
};
/* How a top view colours its panels. */
struct dc_plot_top_opts {
	double ring_R;            /* the ring's circle drawn on each panel [mm] */
	const char *what;         /* the colour bar's quantity with its unit: "z [mm]" */
	int diverging;            /* a blue-white-red scale symmetric about 0 (stress),
	                             else a sequential one (height) */
	int per_panel;            /* 1: each panel its own colour range and bar;
	                             0: one range and one bar for all panels */
	double clip_pct;          /* > 0: the range ends at the clip_pct and 100 - clip_pct
	                             percentiles (said on the bar), values beyond take
	                             the end colours; 0: the full range */
};
/* nstate panels side by side, the cones of each state marked: a line
 * from the centre to the ring along the cone's centre and an arc of the
 * half-angle either side of it, outside the ring. */
int dc_plot_top(const char *path, const struct dc_plot_state *st, int nstate,
                const struct dc_plot_top_opts *o, char *err);
/* The colour range dc_plot_top gives panel k (k < 0: the shared one). */
void dc_plot_top_range(const struct dc_plot_state *st, int nstate,
                       const struct dc_plot_top_opts *o, int k, double *lo, double *hi);
/* The circumferential profiles, one panel per state (own z range each). */
int dc_plot_profiles(const char *path, const struct dc_plot_state *st, int nstate,
                     char *err);

/* A log-log fit in the style of the paper's Figs. 5-6: the n points (x, y
 * > 0), the fitted line y = e^intercept x^slope, the slope with its
 * confidence interval in the legend (below the axes), and (expected
 * finite) the expected slope as a dashed line through the points' centre
 * (in logs). */
struct dc_plot_fit {
	const char *title, *xlabel, *ylabel;   /* labels with units */
	int n;
	const double *x, *y;
	double slope, intercept;      /* of ln y = intercept + slope ln x */
	double slope_lo, slope_hi;    /* NAN: no interval (two points) */
	double conf;                  /* e.g. 0.95 */
	double expected;              /* NAN: none */
};
int dc_plot_fit(const char *path, const struct dc_plot_fit *f, char *err);

/* A page of w x h pixels drawn by draw(ctx) with PLplot calls (PLplot's
 * stream is set up, cmap0 as for the figures above; draw must not
 * allocate: a PLplot error jumps out of it and comes back as DC_EIO).
 * dc_plot_png leaves the PNG in *png (malloc'd, free()), *len bytes; what
 * names it in messages.  dc_plot_draw writes it to path atomically. */
typedef void (*dc_plot_draw_fn)(void *ctx);
int dc_plot_png(const char *what, int w, int h, dc_plot_draw_fn draw, void *ctx,
                unsigned char **png, size_t *len, char *err);
int dc_plot_draw(const char *path, int w, int h, dc_plot_draw_fn draw, void *ctx, char *err);
/* The figures' colour maps (diverging: blue-white-red, else dark blue to
 * yellow): dc_plot_cmap makes one PLplot's cmap1 (inside draw);
 * dc_plot_cmap_rgb gives its colour at t in [0, 1] (clamped; NAN: 0.5). */
void dc_plot_cmap(int diverging);
void dc_plot_cmap_rgb(int diverging, double t, double rgb[3]);

/* The script that redraws a figure with matplotlib (src/io/figscript.c),
 * written atomically to path and made executable: kind "force", "energy",
 * "top", "profiles" or "fit" (src/io/figscripts/KIND.py), config the
 * figure's parameters (a JSON object the script reads as CONFIG: name,
 * format, dir, ...; docs/output.md). */
struct cJSON;
int dc_figscript_write(const char *path, const char *kind, const struct cJSON *config,
                       char *err);

#endif /* DCONE_IO_H */
