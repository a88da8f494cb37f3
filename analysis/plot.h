/*
 * plot.h - the one place that talks to gnuplot (STYLE.md §5).
 *
 * A plot is written as data files plus a .gp script next to the image
 * (reproducible and editable by the user), then gnuplot runs the script.
 * The terminal follows the image's extension: .png (pngcairo), .svg,
 * .pdf (pdfcairo), .txt (dumb). Without gnuplot, the script and data are
 * still written and plot_render() returns AD_ERR_EXTERNAL with a message
 * that says how to install it.
 */
#ifndef AN_PLOT_H
#define AN_PLOT_H

#include <stddef.h>

#include "common/err.h"

struct plot;	/* opaque */

/* out_image: "curve.png" -> writes curve.gp and curve.dat (curve-N.dat). */
int plot_new(const char *out_image, struct plot **out, struct ad_error *err);
void plot_free(struct plot *p);

/* Script lines before the plot command(s): titles, labels, arrows... */
int plot_cmd(struct plot *p, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/*
 * Adds a data block of n rows of n_cols columns (row-major) and returns
 * the path of its data file in *data_path (owned by the plot) so the
 * caller's plot command can refer to it. Written as it is added.
 */
int plot_data(struct plot *p, const double *rows, size_t n, size_t n_cols,
	      const char **data_path, struct ad_error *err);
/* Writes the script, runs gnuplot on it. */
int plot_render(struct plot *p, struct ad_error *err);
/* 1 if a gnuplot executable is on PATH. */
int plot_gnuplot_available(void);

#endif
