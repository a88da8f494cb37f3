build/tests/unit/test_common.o: tests/unit/test_common.c tests/test.h \
 common/err.h common/util.h
tests/test.h:
common/err.h:
common/util.h:
