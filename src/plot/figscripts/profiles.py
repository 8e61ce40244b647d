# --- profiles.py: the circumferential profiles z(phi) at r = 2 R_p / 3, one
# panel per state with its own z range ---
states = CONFIG["states"]
n = len(states)
fig, axs = plt.subplots(n, 1, figsize=(9, 2.6 * n + 0.8), sharex=True,
                        constrained_layout=True, squeeze=False)
for k, s in enumerate(states):
    ax = axs[k][0]
    p = read_csv(here(CONFIG["dir"], "profiles", "circ_step_%06d.csv" % s["step"]))
    ax.plot(p["phi"], p["z"], color="C%d" % k, lw=2)
    ax.set_ylabel("z [mm]")
    ax.set_title(tex(s["label"]), fontsize=10, loc="left")
axs[-1][0].set_xlabel(r"reference angle $\phi$ [rad]")
axs[-1][0].set_xlim(-math.pi, math.pi)
fig.suptitle(r"circumferential profiles $z(\phi)$ at $r = 2R_p/3$, each panel its own z range")
save(fig)
