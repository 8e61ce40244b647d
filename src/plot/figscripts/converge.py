# --- converge.py: dcone converge's observables against q0 (converge.json) ---
obs = json.load(open(here(CONFIG["dir"], "converge.json")))["observables"]
ncol = min(3, len(obs))
nrow = (len(obs) + ncol - 1) // ncol
fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.8 * nrow), squeeze=False,
                         constrained_layout=True)
for ax in axes.flat[len(obs):]:
    ax.set_visible(False)


def num(v):
    return v if isinstance(v, (int, float)) else float("nan")


for ax, o in zip(axes.flat, obs):
    q = np.array([num(lv["q0"]) for lv in o["levels"]])
    f = np.array([num(lv["value"]) for lv in o["levels"]])
    ax.plot(q, f, "o", color="C0", label="levels")
    f0, p, u = num(o["f0"]), num(o["p"]), num(o["u"])
    title = "%s: no extrapolation" % o["name"]
    if math.isfinite(f0):
        title = "%s: $f_0$ = %.4g ± %.2g, p = %.3g" % (o["name"], f0, u if math.isfinite(u) else 0, p)
        ax.errorbar([0], [f0], yerr=[u if math.isfinite(u) else 0], fmt="s", color="C3",
                    capsize=4, label="$f_0$ (± quoted u)")
        fine = [i for i, v in enumerate(f) if math.isfinite(v)]
        if math.isfinite(p) and p > 0 and fine:
            i = fine[-1]
            qq = np.linspace(0, 1.08 * np.nanmax(q), 60)
            ax.plot(qq, f0 + (f[i] - f0) * (qq / q[i]) ** p, "-", color="C3",
                    label="$f_0 + C q_0^p$")
    if o["flags"]:
        title += "\n" + ", ".join(o["flags"])
    ax.set_xlim(left=-0.04 * np.nanmax(q))
    ax.set_xlabel("$q_0$ [mm]")
    ax.set_ylabel(o["name"])
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
save(fig)
