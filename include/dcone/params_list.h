/* Every parameter of a run, declared once.  This file is an X-list: it has
 * no include guard, and whoever includes it first defines
 *	X(kind, key, unit, default, rule, names, description)
 * and undefines it after.  struct dc_params (dcone/params.h) is generated
 * from it field by field, in this order, and so is the table of keys
 * (params.c), so the two cannot diverge.
 *
 *   kind         DOUBLE, INT, LONG, or ENUM (an int written as one of names)
 *   key          the field's name, and the key of case files and KEY=VALUE
 *   unit         "mm", "MPa", "N", "deg"; "-" if none
 *   default      as written in a case file: "30", "hooke", "auto"; the value
 *                is what parsing this text gives (dc_params_defaults)
 *   rule         what a value must satisfy on its own: DC_RULE_<rule>
 *   names        ENUM: the names by value, NULL-ended (params.c)
 *   description  one line, for `dcone run -h` and docs/parameters.md
 *
 * What "auto" resolves to, and from which keys, is declared beside the
 * function that derives it (src/params/derive.c).
 *
 * Defaults: the paper's representative case (Methods), with a ring lip and
 * particle contact radius small against R_r - R_c. */

/* geometry and material */
X(DOUBLE, R_p, "mm", "30", SCALE, NULL,
  "sheet radius")
X(DOUBLE, R_r, "mm", "15", SCALE, NULL,
  "ring radius: the innermost, as the sheet's mid-surface sees it")
X(DOUBLE, R_c, "mm", "11", SCALE0, NULL,
  "clamp radius (0: the centre particle only); for support = pin, the pinned circle's")
X(ENUM, support, "-", "clamp", NAME, support_names,
  "how the load acts: clamp (the disk r <= R_c moved rigidly by d), pin (the particles "
  "on the circle r = R_c moved rigidly by d, free to rotate), indent (a rigid indenter "
  "pushes the free sheet's centre by d; R_c = 0)")
X(DOUBLE, indenter_radius, "mm", "0", SCALE0, NULL,
  "support = indent: the indenter's sphere radius (0: a point force on the centre particle)")
X(DOUBLE, indenter_k, "N/mm^2", "auto", SCALE, NULL,
  "support = indent: the indenter's stiffness K, E = (K/3) delta^3 (LAMMPS fix indent)")
X(DOUBLE, h, "mm", "0.075", SCALE, NULL,
  "sheet thickness")
X(DOUBLE, E, "MPa", "3600", SCALE, NULL,
  "Young's modulus")
X(DOUBLE, q0, "mm", "auto", SCALE, NULL,
  "lattice spacing (bond rest length)")
X(DOUBLE, offset, "mm", "0.1", SCALE0, NULL,
  "in-plane offset of the sheet centre from the ring axis")
X(DOUBLE, offset_angle, "deg", "15", ANGLE, NULL,
  "direction of the offset from the lattice x axis (0 and 30: mirror lines)")
X(DOUBLE, stretch_factor, "-", "1", SCALE, NULL,
  "multiplies Eq. 1's stretching constant (sqrt(3)/4) E h")
X(DOUBLE, bend_factor, "-", "1", SCALE0, NULL,
  "multiplies Eq. 1's bending constant E h^3 / (8 sqrt(3))")
X(DOUBLE, noise, "mm", "0", NONNEG, NULL,
  "amplitude of the initial out-of-plane noise")
X(INT, seed, "-", "1", INT, NULL,
  "seed of that noise")
/* ring contact */
X(DOUBLE, ring_lip, "mm", "0.25", SCALE0, NULL,
  "lip (tube) radius of the ring")
X(DOUBLE, contact_radius, "mm", "auto", SCALE, NULL,
  "contact radius of a sheet particle")
X(ENUM, contact_law, "-", "hooke", NAME, law_names,
  "ring contact law: hooke (k/2) delta^2, hertz (2/5) k delta^2.5")
X(DOUBLE, contact_k, "N/mm | N/mm^1.5", "auto", SCALE, NULL,
  "ring contact stiffness (N/mm for hooke, N/mm^1.5 for hertz)")
X(DOUBLE, contact_ramp, "mm", "auto", NONNEG, NULL,
  "hooke: the stiffness ramps from 0 to contact_k over this penetration (0 = auto)")
X(ENUM, ring_model, "-", "torus", NAME, ring_model_names,
  "the ring: torus (the distance to its centre-line) or particles (fixed particles on "
  "the centre-line, each pushing the sheet by the contact law of its own distance)")
X(DOUBLE, ring_spacing, "mm", "auto", SCALE, NULL,
  "ring_model = particles: arc spacing of the ring's particles along the centre-line")
/* self-contact (docs/model.md, "Self-contact"); the law, stiffness and ramp
 * are the ring's */
X(ENUM, self_contact, "-", "off", NAME, off_on_names,
  "repulsion between particles that are not lattice neighbours: off (the paper's "
  "runs) or on")
X(DOUBLE, self_radius, "mm", "auto", SCALE, NULL,
  "self-contact radius: non-neighbour particles closer than this repel; the "
  "pass-through check counts them")
/* load protocol */
X(DOUBLE, eps_max, "-", "1", POSITIVE, NULL,
  "final packing parameter eps = d / (R_r - R_c)")
X(INT, steps, "-", "200", INT_POS, NULL,
  "load steps from eps = 0 to eps_max")
X(ENUM, protocol, "-", "quasistatic", NAME, protocol_names,
  "quasistatic (each step relaxed), damped (damped MD, clamp at pull_speed) or "
  "continuation (pseudo-arclength along the equilibrium branch, through its folds)")
/* damped dynamics (protocol = damped), in the units mm, g, ms of the LAMMPS
 * deck (forces N, energies mJ) */
X(DOUBLE, md_mass, "g", "auto", POSITIVE, NULL,
  "damped: mass of a particle")
X(DOUBLE, md_dt, "ms", "auto", POSITIVE, NULL,
  "damped: largest time step (lowered to a whole number of steps per load step)")
X(DOUBLE, md_damping, "1/ms", "auto", POSITIVE, NULL,
  "damped: gamma of the viscous force -gamma m v (LAMMPS fix viscous m gamma)")
X(DOUBLE, pull_speed, "mm/ms", "auto", POSITIVE, NULL,
  "damped: speed of the clamp (mm/ms = m/s)")
X(DOUBLE, hold_at_eps, "-", "auto", POSITIVE, NULL,
  "damped: the clamp stops at the first step with eps >= this, for hold_time")
X(DOUBLE, hold_time, "ms", "0", NONNEG, NULL,
  "damped: time the clamp is held still (0: no hold); one more row at its end")
/* pseudo-arclength continuation (protocol = continuation; docs/model.md,
 * "Continuation") */
X(DOUBLE, cont_ds, "mm", "0", NONNEG, NULL,
  "continuation: first arclength step (0: the load step eps_max (R_r - R_c) / steps)")
X(DOUBLE, cont_ds_max, "mm", "0", NONNEG, NULL,
  "continuation: largest arclength step (0: the smaller of 4 load steps and q0)")
X(DOUBLE, cont_ds_min, "mm", "0", NONNEG, NULL,
  "continuation: smallest arclength step; where no point is found above it the stable "
  "path's corner is a fold (the jump next), the unstable branch's end the jump, "
  "elsewhere the run ends (0: 1e-6 load steps; at most cont_ds_max)")
X(DOUBLE, cont_fold_tol, "-", "1e-4", POSITIVE, NULL,
  "continuation: a fold is located where |dd/ds| is below this (< 1)")
X(DOUBLE, cont_unstable_extent, "mm", "0", NONNEG, NULL,
  "continuation: arclength followed along the unstable branch past a fold of the "
  "stable path before the jump to the stable branch (0: 10 load steps)")
X(INT, cont_points, "-", "2000", INT_POS, NULL,
  "continuation: cap on the rows after the flat sheet (cont_points + 1 rows at most; "
  "the run ends at eps_max, the log warns where the cap ends it before)")
/* solver */
X(ENUM, solver, "-", "newton", NAME, solver_names,
  "minimizer: newton (sparse Cholesky) or fire")
X(DOUBLE, ftol, "N", "1e-8", POSITIVE, NULL,
  "converged when every free particle's force is below this")
X(INT, max_iter, "-", "500", INT_POS, NULL,
  "Newton iterations per load step")
X(LONG, fire_max_iter, "-", "200000", INT_POS, NULL,
  "FIRE iterations per load step")
X(DOUBLE, max_step, "mm", "auto", POSITIVE, NULL,
  "largest move of a particle in one iteration")
X(DOUBLE, newton_reuse, "-", "0", FRACTION, NULL,
  "Newton: reuse a factorization while a full step lowers the residual below this "
  "fraction of what it was (0: factorize every iteration)")
X(INT, newton_pcg, "-", "0", INT_NONNEG, NULL,
  "Newton: solve an iteration by at most this many conjugate-gradient iterations "
  "preconditioned with an earlier factorization, else factorize (0: always factorize)")
X(ENUM, predictor, "-", "guarded", NAME, predictor_names,
  "initial guess of a step: secant through the last two equilibria; guarded: not "
  "through a snap (a step that ended > 10 dd from its guess)")
X(INT, unstable_bisect, "-", "0", INT_NONNEG, NULL,
  "Newton: bisections of the load after a snap for the eps at which the branch was "
  "lost (events.csv eps_unstable; 0: the snap step's eps)")
X(ENUM, on_fail, "-", "continue", NAME, on_fail_names,
  "after a step that did not converge: continue or stop")
/* output */
X(INT, dump_every, "-", "10", INT_NONNEG, NULL,
  "snapshot every k steps, and the first and last (0: only those)")
X(ENUM, vtk, "-", "on", NAME, off_on_names,
  "each snapshot also as vtk/step_NNNNNN.vtu, listed in vtk/series.pvd (ParaView)")
X(INT, threads, "-", "1", INT_NONNEG, NULL,
  "OpenMP threads (0: OpenMP's default, all cores)")
/* analysis */
X(DOUBLE, cone_touch, "mm", "auto", POSITIVE, NULL,
  "cones: the sheet touches the ring where their gap is at most this; the lifted arcs "
  "between touching points are the cones")
X(ENUM, cone_angle, "-", "ring", NAME, cone_angle_names,
  "cones: angles about the ring's axis in the deformed sheet (ring) or of the same "
  "material points in the flat sheet (sheet)")
