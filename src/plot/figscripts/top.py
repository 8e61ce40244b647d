# --- top.py: top views of the sheet at the panel states, coloured by a
# snapshot column; one colour scale for all panels unless per_panel ---
states = CONFIG["states"]
field, R = CONFIG["field"], CONFIG["ring_R"]
cones = read_csv(here(CONFIG["dir"], "cones.csv"))
data = [read_dump(here(CONFIG["run"], "snapshots", "step_%06d.dump" % s["step"]))
        for s in states]


def colour_range(values):
    v = np.concatenate([np.asarray(a)[np.isfinite(a)] for a in values])
    p = CONFIG["clip_pct"]
    lo, hi = (np.percentile(v, [p, 100 - p]) if p > 0 else (v.min(), v.max()))
    if CONFIG["diverging"]:
        m = max(abs(lo), abs(hi))
        lo, hi = -m, m
    return lo, hi


vals = [d[field] for d in data]
shared = colour_range(vals)
n = len(states)
fig, axs = plt.subplots(1, n, figsize=(5.2 * n + 1.2, 5.4), constrained_layout=True,
                        squeeze=False)
ext = 1.08 * max([R] + [np.hypot(d["x"], d["y"]).max() for d in data])
cmap = "RdBu_r" if CONFIG["diverging"] else "viridis"
label = tex(CONFIG["what"])
if CONFIG["clip_pct"] > 0:
    label += "\nclipped at the %g and %g percentiles" % (CONFIG["clip_pct"],
                                                         100 - CONFIG["clip_pct"])
for k, (s, d) in enumerate(zip(states, data)):
    ax = axs[0][k]
    lo, hi = colour_range([vals[k]]) if CONFIG["per_panel"] else shared
    sc = ax.scatter(d["x"], d["y"], c=np.clip(vals[k], lo, hi), s=4, cmap=cmap,
                    vmin=lo, vmax=hi, linewidths=0)
    t = np.linspace(0, 2 * np.pi, 256)
    ax.plot(R * np.cos(t), R * np.sin(t), "k", lw=1.2)
    for j in range(len(cones["step"])):
        if int(cones["step"][j]) != s["step"] or int(cones["major"][j]) != 1:
            continue
        a, h = cones["centre"][j], cones["half_angle"][j]
        ax.plot([0, R * np.cos(a)], [0, R * np.sin(a)], "k--", lw=1)
        t = np.linspace(a - h, a + h, 64)
        ax.plot(1.05 * R * np.cos(t), 1.05 * R * np.sin(t), "k", lw=2.5)
        ax.text(1.3 * R * np.cos(a), 1.3 * R * np.sin(a), "%.0f°" % math.degrees(h),
                ha="center", va="center", fontsize=9)
    ax.set_xlim(-ext, ext)
    ax.set_ylim(-ext, ext)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    if k == 0:
        ax.set_ylabel("y [mm]")
    ax.set_title(tex(s["label"]).replace(": ", "\n", 1), fontsize=10)
    if CONFIG["per_panel"] or k == n - 1:
        fig.colorbar(sc, ax=ax, shrink=0.85).set_label(label)
save(fig)
