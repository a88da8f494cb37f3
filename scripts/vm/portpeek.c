/*
 * portpeek.c - the check-comedi guest's read-back of a PC parallel port's
 * data lines, independent of comedi and of aerodaq: the port's registers
 * are read with inb() after ioperm(). (The Debian cloud kernel has no
 * /dev/port, CONFIG_DEVPORT is off; ioperm needs only root.) The data
 * register of a port that drives its lines reads back the output latch
 * (IBM PC parallel port: base+0 data, base+2 control, control bit 5 set =
 * lines released for input; qemu hw/char/parallel.c returns the latch).
 *
 *   portpeek BASE BIT [INTERVAL_S]
 *
 * Prints "dio 1" when data bit BIT is set and the port drives its lines,
 * "dio 0" otherwise, and "dio-bad data=0x.. ctrl=0x.." when a data line
 * other than BIT is high (the wrong line was driven). With INTERVAL_S it
 * repeats until killed, one flushed line per reading.
 */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/io.h>
#include <time.h>

#define PORT_DATA 0
#define PORT_CTRL 2
#define PORT_CTRL_INPUT 0x20	/* bidirectional port: data lines released */

static void reading(unsigned base, unsigned bit)
{
	unsigned data = inb(base + PORT_DATA), ctrl = inb(base + PORT_CTRL);
	int driven = !(ctrl & PORT_CTRL_INPUT);

	if (driven && (data & ~(1u << bit) & 0xff))
		printf("dio-bad data=0x%02x ctrl=0x%02x\n", data, ctrl);
	else
		printf("dio %d\n", driven && (data >> bit & 1));
	fflush(stdout);
}

int main(int argc, char **argv)
{
	if (argc < 3 || argc > 4) {
		fprintf(stderr, "usage: portpeek BASE BIT [INTERVAL_S]\n");
		return 2;
	}
	unsigned long base = strtoul(argv[1], NULL, 0), bit = strtoul(argv[2], NULL, 0);
	double interval_s = argc == 4 ? strtod(argv[3], NULL) : 0;
	if (base == 0 || base > 0xfff8 || bit > 7 || interval_s < 0) {
		fprintf(stderr, "portpeek: bad BASE, BIT or INTERVAL_S\n");
		return 2;
	}
	if (ioperm(base, 3, 1) != 0) {
		fprintf(stderr, "portpeek: ioperm 0x%lx: %s\n", base, strerror(errno));
		return 1;
	}
	struct timespec ts = { (time_t)interval_s,
			       (long)((interval_s - (double)(time_t)interval_s) * 1e9) };
	for (;;) {
		reading((unsigned)base, (unsigned)bit);
		if (interval_s <= 0)
			return 0;
		nanosleep(&ts, NULL);
	}
}
