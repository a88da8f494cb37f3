/*
 * linescan FILE - the ceiling a text reader is measured against: read
 * FILE's bytes with read(2) in 1 MiB blocks and find every line end with
 * memchr(3), nothing else. Prints "LINES BYTES". The work any reader of a
 * line-oriented file must do at the least (the page-cache copy and one
 * scan of the bytes); a whole process, like the command it is compared
 * with, so the process start is in both (bench_peers.sh).
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define LINESCAN_BLOCK_BYTES (1u << 20)

int main(int argc, char **argv)
{
	unsigned long long lines = 0, bytes = 0;
	char *buf;
	ssize_t got;
	int fd;

	if (argc != 2) {
		fprintf(stderr, "usage: linescan FILE\n");
		return 2;
	}
	fd = open(argv[1], O_RDONLY);
	if (fd < 0) {
		fprintf(stderr, "linescan: %s: %s\n", argv[1], strerror(errno));
		return 2;
	}
	buf = malloc(LINESCAN_BLOCK_BYTES);
	if (!buf) {
		fprintf(stderr, "linescan: out of memory\n");
		return 1;
	}
	while ((got = read(fd, buf, LINESCAN_BLOCK_BYTES)) > 0) {
		const char *p = buf, *end = buf + got;
		while ((p = memchr(p, '\n', (size_t)(end - p))) != NULL) {
			lines++;
			p++;
		}
		bytes += (unsigned long long)got;
	}
	if (got < 0) {
		fprintf(stderr, "linescan: %s: %s\n", argv[1], strerror(errno));
		return 1;
	}
	free(buf);
	close(fd);
	printf("%llu %llu\n", lines, bytes);
	return 0;
}
