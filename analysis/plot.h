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
/*
 * 0 if out_image names an image plot_new can make (.png, .svg, .pdf, .txt),
 * else AD_ERR_ARG with the message plot_new would give: a command checks
 * its --plot value before any work.
 */
int plot_name_check(const char *out_image, struct ad_error *err);

/* Script lines before the plot command(s): titles, labels, arrows... */
int plot_cmd(struct plot *p, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/*
 * Adds a data block of n rows of n_cols columns (row-major) and returns
 * the path of its data file in *data_path (owned by the plot) so the
 * caller's plot command can refer to it. Written as it is added.
 */
int plot_data(struct plot *p, const double *rows, size_t n, size_t n_cols,
	      const char **data_path, struct ad_error *err);
/*
 * s as a gnuplot string literal in single quotes (a quote doubled, line
 * breaks as spaces), truncated to fit size: a file name or a database
 * field in a title can then never end the string or start a command.
 * Returns buf.
 */
const char *plot_quote(char *buf, size_t size, const char *s);
/*
 * Rows (t, y) for a line of n samples, at most 2 * max(1, max_rows / 2)
 * of them: every sample when n <= max_rows, else the minimum and maximum
 * of each of max_rows / 2 equal buckets in time order, so the envelope
 * (a spike, the ringing's extent) survives. rows holds 2 * (max_rows + 2)
 * doubles; returns the number of rows written.
 */
size_t plot_envelope(const double *t, const double *y, size_t n, size_t max_rows, double *rows);
/* Writes the script, runs gnuplot on it. */
int plot_render(struct plot *p, struct ad_error *err);
/* 1 if a gnuplot executable is on PATH. */
int plot_gnuplot_available(void);

#endif
