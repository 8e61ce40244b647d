# --- fit.py: a fit of dcone fit (fits.json) on log-log axes ---
fits = json.load(open(here(CONFIG["dir"], "fits.json")))["fits"]
f = next(x for x in fits if x["name"] == CONFIG["fit"])
x, y = np.array(f["x_values"]), np.array(f["y_values"])
fig, ax = plt.subplots(figsize=(8, 6.6), constrained_layout=True)
ax.loglog(x, y, "o", color="C0", label="points (n = %d)" % len(x))
xl = np.array([x.min() / 1.1, x.max() * 1.1])
ci = ""
if isinstance(f.get("slope_lo"), (int, float)) and isinstance(f.get("slope_hi"), (int, float)):
    ci = " ± %.2g (%.0f %% CI)" % (0.5 * (f["slope_hi"] - f["slope_lo"]),
                                    100 * json.load(open(here(CONFIG["dir"], "fits.json")))
                                    ["confidence"])
ax.loglog(xl, np.exp(f["intercept"]) * xl ** f["slope"], "-", color="C3",
          label="fit: slope %.3g%s" % (f["slope"], ci))
if isinstance(f.get("expected_slope"), (int, float)):
    cx, cy = np.mean(np.log(x)), np.mean(np.log(y))
    ax.loglog(xl, np.exp(cy + f["expected_slope"] * (np.log(xl) - cx)), "--", color="0.5",
              label="expected slope %g" % f["expected_slope"])
# plain numbers at the ticks; the minor ticks labelled too where an axis spans
# under a decade and a half
plain = matplotlib.ticker.FuncFormatter(lambda v, _: "%g" % v)
for axis, v in ((ax.xaxis, x), (ax.yaxis, y)):
    axis.set_major_formatter(plain)
    if math.log10(v.max() / v.min()) < 1.5:
        axis.set_minor_formatter(plain)
ax.set_xlabel(tex(CONFIG["xlabel"]))
ax.set_ylabel(tex(CONFIG["ylabel"]))
ax.set_title("%s: %s against %s" % (f["name"], f["y"], f["x"]), fontsize=10)
ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
save(fig)
