/* What a program that links libdcone may set about its figures. */
#ifndef DCONE_PLOT_H
#define DCONE_PLOT_H

/* A program's hold on its process around each figure.  PLplot draws one
 * figure at a time in the process (its state is the process's: the
 * library holds a lock from the first PLplot call of a figure to its
 * last), and PLplot and the font libraries under it print some warnings
 * straight to stderr, which the library leaves alone.  A program that owns
 * its process may silence them: enter(ctx) is called, under that lock,
 * before the first PLplot call of each figure and leave(ctx) after its
 * last (the dcone program points fd 2 at /dev/null in between).  NULL
 * (the default): none.  Set once, before any figure is drawn. */
struct dc_plot_guard {
	void (*enter)(void *ctx);
	void (*leave)(void *ctx);
	void *ctx;
};
void dc_plot_set_guard(const struct dc_plot_guard *g);

#endif /* DCONE_PLOT_H */
