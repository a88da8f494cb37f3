build/common/cli.o: common/cli.c common/cli.h common/err.h common/log.h \
 common/util.h
common/cli.h:
common/err.h:
common/log.h:
common/util.h:
