# --- sheet3d.py: the sheet in 3-D at the panel states, the lattice's
# triangles coloured by height (a scale per panel), the ring's innermost
# circle and the clamp's rim ---
import matplotlib.tri as mtri  # noqa: E402

states = CONFIG["states"]
R, R_c, q0 = CONFIG["ring_R"], CONFIG["clamp_R"], CONFIG["q0"]
snap = [read_dump(here(CONFIG["run"], "snapshots", "step_%06d.dump" % s["step"]))
        for s in states]
flat = read_dump(here(CONFIG["run"], "snapshots", "step_000000.dump"))
# the lattice's triangles: the Delaunay triangulation of the flat sheet,
# less the slivers it adds across the rim (an edge longer than the lattice
# spacing q0, with room for rounding)
tri = mtri.Triangulation(flat["x"], flat["y"])
t = tri.triangles
edge = np.max([np.hypot(flat["x"][t[:, a]] - flat["x"][t[:, b]],
                        flat["y"][t[:, a]] - flat["y"][t[:, b]])
               for a, b in ((0, 1), (1, 2), (2, 0))], axis=0)
t = t[edge < 1.01 * q0]
n = len(states)
fig = plt.figure(figsize=(5.6 * n, 5.2), constrained_layout=True)
c = np.linspace(0, 2 * np.pi, 256)
for k, (s, d) in enumerate(zip(states, snap)):
    ax = fig.add_subplot(1, n, k + 1, projection="3d")
    surf = ax.plot_trisurf(d["x"], d["y"], d["z"], triangles=t, cmap="viridis",
                           linewidth=0, antialiased=True, shade=True)
    ax.plot(R * np.cos(c), R * np.sin(c), np.zeros_like(c), color="0.4", lw=2)
    zc = d["z"][d["type"] == 2].mean() if np.any(d["type"] == 2) else 0.0
    ax.plot(R_c * np.cos(c), R_c * np.sin(c), np.full_like(c, zc), color="0.15", lw=2)
    ax.view_init(elev=32, azim=-60)
    ax.set_box_aspect((1, 1, 0.45))
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title(tex(s["label"]).replace(": ", "\n", 1), fontsize=10)
    fig.colorbar(surf, ax=ax, shrink=0.6, pad=0.1).set_label("height z [mm]")
save(fig)
