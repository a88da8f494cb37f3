build/common/util.o: common/util.c common/util.h common/err.h
common/util.h:
common/err.h:
