/*
 * plot.c - gnuplot scripts and data files next to the image; the only
 * code that runs gnuplot (STYLE.md §5).
 *
 * The script refers to its data files and image by their base names and
 * gnuplot runs in the script's directory, so the user can edit the .gp
 * and rerun `gnuplot curve.gp` there. gnuplot's stdout goes to
 * /dev/null (a command printing --json must print nothing else); its
 * stderr is captured and the first lines put into the error message.
 */
#include "analysis/plot.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/util.h"

#define PLOT_INSTALL_HINT "install it with: apt-get install gnuplot-nox"

struct plot {
	char *dir;		/* directory of the image ("." if none) */
	char *image;		/* image base name */
	char *stem;		/* base name without extension */
	char *script_path;	/* full path of the .gp */
	const char *terminal;	/* gnuplot terminal line */
	char **cmds;
	size_t n_cmds, cap_cmds;
	char **data;		/* data file base names */
	size_t n_data;
};

static const struct {
	const char *ext;
	const char *terminal;
} plot_terminals[] = {
	{ ".png", "set terminal pngcairo size 1000,650 enhanced font 'sans,10'" },
	{ ".svg", "set terminal svg size 1000,650 enhanced font 'sans,10'" },
	{ ".pdf", "set terminal pdfcairo size 10in,6.5in enhanced font 'sans,10'" },
	{ ".txt", "set terminal dumb size 100,32" },
};

static char *path_join(const char *dir, const char *name)
{
	size_t n = strlen(dir) + strlen(name) + 2;
	char *p = malloc(n);

	if (p)
		snprintf(p, n, "%s/%s", dir, name);
	return p;
}

/* The terminal for out_image's extension, or -1. */
static int plot_terminal_of(const char *out_image)
{
	const char *slash, *base, *dot;

	if (!out_image || !*out_image)
		return -1;
	slash = strrchr(out_image, '/');
	base = slash ? slash + 1 : out_image;
	dot = strrchr(base, '.');
	if (!dot || dot == base)
		return -1;
	for (size_t i = 0; i < AD_ARRAY_SIZE(plot_terminals); i++)
		if (strcasecmp(dot, plot_terminals[i].ext) == 0)
			return (int)i;
	return -1;
}

int plot_name_check(const char *out_image, struct ad_error *err)
{
	if (!out_image || !*out_image)
		return ad_error_set(err, AD_ERR_ARG, "plot: no output file given");
	if (plot_terminal_of(out_image) < 0)
		return ad_error_set(err, AD_ERR_ARG,
				    "plot: %s: expected an image name ending in .png, .svg, "
				    ".pdf or .txt", out_image);
	return 0;
}

size_t plot_envelope(const double *t, const double *y, size_t n, size_t max_rows, double *rows)
{
	size_t nr = 0, buckets = max_rows / 2 ? max_rows / 2 : 1;

	if (n <= max_rows) {
		for (size_t i = 0; i < n; i++, nr++) {
			rows[2 * nr] = t[i];
			rows[2 * nr + 1] = y[i];
		}
		return nr;
	}
	for (size_t b = 0; b < buckets; b++) {
		size_t a = b * n / buckets, e = (b + 1) * n / buckets, imin = a, imax = a;
		for (size_t i = a; i < e; i++) {
			if (y[i] < y[imin])
				imin = i;
			if (y[i] > y[imax])
				imax = i;
		}
		/* the two in time order; one row when they are the same sample */
		size_t first = imin < imax ? imin : imax, second = imin < imax ? imax : imin;
		rows[2 * nr] = t[first];
		rows[2 * nr++ + 1] = y[first];
		if (second != first) {
			rows[2 * nr] = t[second];
			rows[2 * nr++ + 1] = y[second];
		}
	}
	return nr;
}

const char *plot_quote(char *buf, size_t size, const char *s)
{
	size_t n = 0;

	if (size < 3) {
		if (size)
			buf[0] = '\0';
		return buf;
	}
	buf[n++] = '\'';
	/* each step writes at most 2 and leaves room for the closing quote */
	for (; s && *s && n + 3 < size; s++) {
		if (*s == '\'')
			buf[n++] = '\'';	/* '' is a quote inside '...' */
		buf[n++] = *s == '\n' || *s == '\r' ? ' ' : *s;
	}
	buf[n++] = '\'';
	buf[n] = '\0';
	return buf;
}

int plot_new(const char *out_image, struct plot **out, struct ad_error *err)
{
	const char *slash, *base, *dot;
	struct plot *p;
	int i, rc;

	*out = NULL;
	if ((rc = plot_name_check(out_image, err)))
		return rc;
	i = plot_terminal_of(out_image);
	slash = strrchr(out_image, '/');
	base = slash ? slash + 1 : out_image;
	dot = strrchr(base, '.');
	p = calloc(1, sizeof(*p));
	if (!p)
		return ad_error_set(err, AD_ERR_NOMEM, "plot: out of memory");
	p->terminal = plot_terminals[i].terminal;
	if (slash == out_image)
		p->dir = ad_strdup("/");
	else if (slash)
		p->dir = strndup(out_image, (size_t)(slash - out_image));
	else
		p->dir = ad_strdup(".");
	p->image = ad_strdup(base);
	p->stem = strndup(base, (size_t)(dot - base));
	if (p->stem) {
		char gp[4096];
		snprintf(gp, sizeof(gp), "%s.gp", p->stem);
		p->script_path = p->dir ? path_join(p->dir, gp) : NULL;
	}
	if (!p->dir || !p->image || !p->stem || !p->script_path) {
		plot_free(p);
		return ad_error_set(err, AD_ERR_NOMEM, "plot: out of memory");
	}
	*out = p;
	return 0;
}

void plot_free(struct plot *p)
{
	if (!p)
		return;
	for (size_t i = 0; i < p->n_cmds; i++)
		free(p->cmds[i]);
	for (size_t i = 0; i < p->n_data; i++)
		free(p->data[i]);
	free(p->cmds);
	free(p->data);
	free(p->dir);
	free(p->image);
	free(p->stem);
	free(p->script_path);
	free(p);
}

int plot_cmd(struct plot *p, const char *fmt, ...)
{
	va_list ap;
	char *line;

	va_start(ap, fmt);
	if (vasprintf(&line, fmt, ap) < 0) {
		va_end(ap);
		return AD_ERR_NOMEM;
	}
	va_end(ap);
	if (p->n_cmds == p->cap_cmds) {
		size_t cap = p->cap_cmds ? 2 * p->cap_cmds : 16;
		char **c = realloc(p->cmds, cap * sizeof(*c));
		if (!c) {
			free(line);
			return AD_ERR_NOMEM;
		}
		p->cmds = c;
		p->cap_cmds = cap;
	}
	p->cmds[p->n_cmds++] = line;
	return 0;
}

int plot_data(struct plot *p, const double *rows, size_t n, size_t n_cols,
	      const char **data_path, struct ad_error *err)
{
	char name[4096], *full, **d;
	FILE *f;

	if (p->n_data == 0)
		snprintf(name, sizeof(name), "%s.dat", p->stem);
	else
		snprintf(name, sizeof(name), "%s-%zu.dat", p->stem, p->n_data + 1);
	d = realloc(p->data, (p->n_data + 1) * sizeof(*d));
	if (!d)
		return ad_error_set(err, AD_ERR_NOMEM, "plot: out of memory");
	p->data = d;
	full = path_join(p->dir, name);
	if (!full || !(p->data[p->n_data] = ad_strdup(name))) {
		free(full);
		return ad_error_set(err, AD_ERR_NOMEM, "plot: out of memory");
	}
	f = fopen(full, "w");
	if (!f) {
		int e = errno;
		free(p->data[p->n_data]);
		ad_error_set(err, AD_ERR_IO, "%s: cannot write: %s", full, strerror(e));
		free(full);
		return AD_ERR_IO;
	}
	fprintf(f, "# written by aerodaq for %s.gp\n", p->stem);
	for (size_t r = 0; r < n; r++) {
		for (size_t c = 0; c < n_cols; c++)
			fprintf(f, c ? " %.9g" : "%.9g", rows[r * n_cols + c]);
		fputc('\n', f);
	}
	if ((ferror(f) | fclose(f)) != 0) {
		int e = errno;
		free(p->data[p->n_data]);
		ad_error_set(err, AD_ERR_IO, "%s: write failed: %s", full, strerror(e));
		free(full);
		return AD_ERR_IO;
	}
	free(full);
	*data_path = p->data[p->n_data++];
	return 0;
}

int plot_gnuplot_available(void)
{
	const char *path = getenv("PATH");
	char buf[4096];

	if (!path)
		return 0;
	while (*path) {
		const char *colon = strchr(path, ':');
		size_t len = colon ? (size_t)(colon - path) : strlen(path);
		struct stat st;

		/* An empty PATH element means the current directory (POSIX). */
		snprintf(buf, sizeof(buf), "%.*s/gnuplot", (int)len,
			 len ? path : ".");
		if (stat(buf, &st) == 0 && S_ISREG(st.st_mode) &&
		    access(buf, X_OK) == 0)
			return 1;
		if (!colon)
			break;
		path = colon + 1;
	}
	return 0;
}

/* Writes the gp script: terminal, output, the caller's lines. */
static int plot_write_script(struct plot *p, struct ad_error *err)
{
	FILE *f = fopen(p->script_path, "w");

	if (!f)
		return ad_error_set(err, AD_ERR_IO, "%s: cannot write: %s",
				    p->script_path, strerror(errno));
	fprintf(f, "# gnuplot script written by aerodaq; run it in this directory:\n"
		   "#   gnuplot %s.gp\n", p->stem);
	fprintf(f, "%s\n", p->terminal);
	fputs("set output '", f);
	for (const char *s = p->image; *s; s++) {
		if (*s == '\'')
			fputc('\'', f);	/* '' is a quote inside '...' */
		fputc(*s, f);
	}
	fputs("'\n", f);
	for (size_t i = 0; i < p->n_cmds; i++)
		fprintf(f, "%s\n", p->cmds[i]);
	fputs("unset output\n", f);
	if (fclose(f) != 0)
		return ad_error_set(err, AD_ERR_IO, "%s: write failed: %s",
				    p->script_path, strerror(errno));
	return 0;
}

int plot_render(struct plot *p, struct ad_error *err)
{
	int rc, pipefd[2], status;
	char script[4096], msg[600];
	size_t len = 0;
	pid_t pid;

	rc = plot_write_script(p, err);
	if (rc)
		return rc;
	if (!plot_gnuplot_available())
		return ad_error_set(err, AD_ERR_EXTERNAL,
				    "gnuplot not found; " PLOT_INSTALL_HINT
				    " (the script %s and its data are written; run "
				    "'gnuplot %s.gp' in %s to draw %s)",
				    p->script_path, p->stem, p->dir, p->image);
	snprintf(script, sizeof(script), "%s.gp", p->stem);
	if (pipe(pipefd) != 0)
		return ad_error_set(err, AD_ERR_EXTERNAL, "plot: pipe: %s", strerror(errno));
	fflush(NULL);
	pid = fork();
	if (pid < 0) {
		close(pipefd[0]);
		close(pipefd[1]);
		return ad_error_set(err, AD_ERR_EXTERNAL, "plot: fork: %s", strerror(errno));
	}
	if (pid == 0) {
		int devnull = open("/dev/null", O_RDWR);
		if (devnull >= 0) {
			dup2(devnull, STDIN_FILENO);
			dup2(devnull, STDOUT_FILENO);
		}
		dup2(pipefd[1], STDERR_FILENO);
		close(pipefd[0]);
		close(pipefd[1]);
		if (chdir(p->dir) != 0)
			_exit(126);
		execlp("gnuplot", "gnuplot", script, (char *)NULL);
		_exit(127);
	}
	close(pipefd[1]);
	for (;;) {
		char chunk[512];
		ssize_t got = read(pipefd[0], chunk, sizeof(chunk));
		if (got < 0 && errno == EINTR)
			continue;
		if (got <= 0)
			break;
		for (ssize_t i = 0; i < got && len < sizeof(msg) - 1; i++)
			msg[len++] = chunk[i] == '\n' ? ' ' : chunk[i];
	}
	msg[len] = '\0';
	close(pipefd[0]);
	while (waitpid(pid, &status, 0) < 0)
		if (errno != EINTR)
			return ad_error_set(err, AD_ERR_EXTERNAL, "plot: waitpid: %s",
					    strerror(errno));
	if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
		return ad_error_set(err, AD_ERR_EXTERNAL,
				    "gnuplot failed on %s (status %d): %s", p->script_path,
				    WIFEXITED(status) ? WEXITSTATUS(status) : -1,
				    len ? ad_strtrim(msg) : "no message");
	return 0;
}
