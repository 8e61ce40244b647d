# --- energy.py: the energy of each term (stretching, bending, ring contact, ...; log axis) ---
steps = read_csv(here(CONFIG["dir"], "steps.csv"))
fig, ax = plt.subplots(figsize=(10, 6), constrained_layout=True)
eps = np.array(steps["eps"])
top = 0
# one curve per energy term of the run (CONFIG["terms"]: steps.csv column, legend)
colours = ["C0", "C3", "C2", "C1", "C4", "C5", "C6", "C7", "C8", "C9"]
for k, term in enumerate(CONFIG["terms"]):
    col, name, c = term["column"], term["legend"], colours[k % len(colours)]
    e = np.array(steps[col], dtype=float)
    e[e <= 0] = np.nan
    top = max(top, np.nanmax(e) if np.isfinite(e).any() else 0)
    ax.semilogy(eps, e, color=c, lw=2, label=name)
evp = here(CONFIG["dir"], "events.csv")
if os.path.exists(evp):
    for k, e in enumerate(read_csv(evp)["eps"]):
        ax.axvline(e, ls="--", lw=0.8, color="0.5", label="cone events" if k == 0 else None)
if top > 0:
    ax.set_ylim(bottom=top * 1e-6)
ax.set_xlabel(r"confinement $\epsilon = %s$" % CONFIG["eps_def"])
ax.set_ylabel("energy [mJ]")
ax.set_title("energy of the sheet (log scale)")
ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
save(fig)
