# --- fit.py: a fit of dcone fit (fits.json): log-log axes, or linear ones for a straight line ---
fits = json.load(open(here(CONFIG["dir"], "fits.json")))["fits"]
f = next(x for x in fits if x["name"] == CONFIG["fit"])
x, y = np.array(f["x_values"]), np.array(f["y_values"])
fig, ax = plt.subplots(figsize=(8, 6.6), constrained_layout=True)
conf = json.load(open(here(CONFIG["dir"], "fits.json")))["confidence"]
num = lambda v: isinstance(v, (int, float))
if f.get("model") == "linear":
    # the straight line from x = 0, its value there (the extrapolation) with its interval
    ax.plot(x, y, "o", color="C0", label="points (n = %d)" % len(x))
    xl = np.array([min(0.0, x.min()), x.max() * 1.05])
    ax.plot(xl, f["intercept"] + f["slope"] * xl, "-", color="C3",
            label="fit: y = %.4g %+.4g x" % (f["intercept"], f["slope"]))
    if num(f.get("intercept_lo")) and num(f.get("intercept_hi")):
        ax.errorbar([0], [f["intercept"]], yerr=[[f["intercept"] - f["intercept_lo"]],
                    [f["intercept_hi"] - f["intercept"]]], fmt="x", color="C3", ms=10, capsize=6,
                    label="at x = 0: %.4g ± %.2g (%.0f %% CI)"
                    % (f["intercept"], 0.5 * (f["intercept_hi"] - f["intercept_lo"]), 100 * conf))
else:
    ax.loglog(x, y, "o", color="C0", label="points (n = %d)" % len(x))
    xl = np.array([x.min() / 1.1, x.max() * 1.1])
    ci = ""
    if num(f.get("slope_lo")) and num(f.get("slope_hi")):
        ci = " ± %.2g (%.0f %% CI)" % (0.5 * (f["slope_hi"] - f["slope_lo"]), 100 * conf)
    ax.loglog(xl, np.exp(f["intercept"]) * xl ** f["slope"], "-", color="C3",
              label="fit: slope %.3g%s" % (f["slope"], ci))
    if num(f.get("expected_slope")):
        cx, cy = np.mean(np.log(x)), np.mean(np.log(y))
        ax.loglog(xl, np.exp(cy + f["expected_slope"] * (np.log(xl) - cx)), "--", color="0.5",
                  label="expected slope %g" % f["expected_slope"])
    # plain numbers at the ticks; the minor ticks labelled too where an axis
    # spans under a decade and a half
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
