/* The analysis of a run directory's snapshots, or of LAMMPS dumps of the
 * same kind of sheet written by another program (dcone analyze,
 * docs/output.md): every observable recomputed from the positions. */
#ifndef DCONE_RUN_ANALYZE_H
#define DCONE_RUN_ANALYZE_H

#include "dcone/experiment.h"

struct dc_analyze_opts {
	const char *dir;       /* the run directory, or NULL with dump */
	const char *dump;      /* LAMMPS text dump(s): a file or a glob; NULL: dir's */
	const char *data;      /* with dump: reference positions from a LAMMPS data
	                          file's Atoms section, or NULL: from the first frame */
	int offset_given;      /* with dump: the reference centre is p's offset (else
	                          the first frame's centroid) */
};

/* Analyses into the directory out (created if absent) for the resolved
 * parameters p of the run (dir mode: its case.ini).
 *
 * dir: the positions from dir/snapshots/step_*.dump; eps, force,
 * energies and the solver record of those steps from dir/steps.csv (if
 * present).
 *
 * dump: the sheet is dcone's lattice for p, and every atom is matched to
 * a site by its reference position: within q0/4 of a distinct one.  The
 * load is the support's (dc_support_load) less that of the reference,
 * eps = d / (R_r - R_c); energies and the support's force from the model
 * at the positions.
 *
 * Every output numbers a snapshot by its load step (dir: the step of its
 * file name; dump: its TIMESTEP).  Writes out/steps.csv (the snapshots'
 * steps), cones.csv, events.csv, summary.json, profiles/ and figures/;
 * *nsnap: the snapshots analysed. */
int dc_analyze(const struct dc_params *p, const struct dc_analyze_opts *o, const char *out,
               int *nsnap, char *err);

#endif /* DCONE_RUN_ANALYZE_H */
