build/common/aerodaq.o: common/aerodaq.c common/cli.h common/err.h
common/cli.h:
common/err.h:
