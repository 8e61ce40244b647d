"""Units of the run directory's columns and keys (docs/output.md).

"" is a pure number.  tests/python/test_library.py checks STEPS against
the library's own column table (dc_driver_column_unit), so the two cannot
drift apart.
"""

STEPS = {
    "step": "", "eps": "", "d": "mm", "force": "N",
    "E_stretch": "mJ", "E_bend": "mJ", "E_contact": "mJ", "E_self": "mJ",
    "E_indenter": "mJ",
    "n_contact": "", "max_penetration": "mm", "residual": "N",
    "iterations": "", "converged": "", "stable": "", "n_shifted": "",
    "eps_unstable": "", "E_kin": "mJ", "time": "ms", "self_close": "", "self_cross": "",
    "n_w": "", "A_w": "mm", "n_cones": "", "n_narrow": "", "theta_c": "rad",
    "seconds": "s",
}

CONES = {
    "step": "", "eps": "", "index": "", "centre": "rad", "half_angle": "rad",
    "major": "", "lift": "mm", "lo": "rad", "hi": "rad",
}

EVENTS = {
    "step": "", "eps": "", "force_before": "N", "force_after": "N",
    "n_before": "", "n_cones": "", "n_new": "", "centre": "rad",
    "theta_c": "rad", "eps_unstable": "",
}

SUMMARY = {
    "n_w": "", "eps_w": "", "w_step": "", "F_c": "N", "eps_c": "",
    "F_c_step": "", "first_cone_step": "", "eps_first": "", "drop_first": "N",
    "N_max": "", "n_cones_end": "", "theta_c": "rad", "theta_c_first": "rad",
    "n_narrow_max": "", "n_events": "", "steps": "", "converged_steps": "",
    "all_converged": "", "unstable_steps": "", "total_iterations": "",
    "wall_seconds": "s",
}

# the per-particle columns of a snapshot (docs/output.md, "snapshots/")
SNAPSHOT = {
    "id": "", "type": "", "x": "mm", "y": "mm", "z": "mm", "f_contact": "N",
    "e_stretch": "mJ", "e_bend": "mJ", "S_rr": "N/mm", "S_pp": "N/mm",
    "S_rp": "N/mm", "e_bend_density": "mJ/mm^2",
}

PROFILE_CIRC = {"phi": "rad", "z": "mm"}

# sweep.csv: the summary's columns, the parameters' (from params.json's
# table when a point is read) and these
SWEEP = dict(SUMMARY, point="", dir="", status="", message="")
