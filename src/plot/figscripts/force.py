# --- force.py: the force on the support (clamp, pin, indenter) against eps, F_c and the events ---
steps = read_csv(here(CONFIG["dir"], "steps.csv"))
fig, ax = plt.subplots(figsize=(10, 6), constrained_layout=True)
ax.plot(steps["eps"], steps["force"], color="C0", lw=2, label=r"$F(\epsilon)$")
evp = here(CONFIG["dir"], "events.csv")
ev = read_csv(evp) if os.path.exists(evp) else {"eps": []}
lines = []
for k, e in enumerate(ev["eps"]):
    ax.axvline(e, ls="--", lw=0.8, color="0.5")
    ax.annotate(str(k + 1), (e, 1.0), xycoords=("data", "axes fraction"),
                xytext=(0, 2 + 10 * (k % 3)), textcoords="offset points", ha="center",
                va="bottom", color="C3", fontsize=9)
    lines.append("%d: $\\epsilon$ = %.3g, N %d $\\to$ %d"
                 % (k + 1, e, ev["n_before"][k], ev["n_cones"][k]))
if ev["eps"]:
    ax.plot(ev["eps"], ev["force_after"], "*", color="C3", ms=9,
            label="events (dashed, numbered)")
summ = json.load(open(here(CONFIG["dir"], "summary.json")))
Fc, ec = summ.get("F_c"), summ.get("eps_c")
if isinstance(Fc, (int, float)) and isinstance(ec, (int, float)):
    ax.plot([ec], [Fc], "x", color="C2", ms=11, mew=2.5,
            label=r"$F_c$ = %.4g N at $\epsilon_c$ = %.3g" % (Fc, ec))
    ax.axhline(Fc, ls=":", lw=1, color="C2")
ax.set_xlabel(r"confinement $\epsilon = %s$" % CONFIG["eps_def"])
ax.set_ylabel("force on the %s $F$ [N]" % CONFIG["load_on"])
ax.set_ylim(bottom=min(0, np.nanmin(steps["force"])))
leg = ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
if lines:
    ax.text(1.04, 0.70, "\n".join(lines[:15]), transform=ax.transAxes, va="top", fontsize=9)
ax.set_title("force on the %s" % CONFIG["load_on"], pad=28)
save(fig)
