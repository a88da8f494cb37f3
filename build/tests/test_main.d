build/tests/test_main.o: tests/test_main.c tests/test.h common/log.h
tests/test.h:
common/log.h:
