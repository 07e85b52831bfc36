# Makefile for the pipeclamp C library (pipeclamp_derive 0.2.0, design "<reference design>").
# Generated from derive/templates/Makefile.j2; do not edit.
#   make            static library libpipeclamp.a, shared library libpipeclamp.so, the examples
#   make check      build and run the examples
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra
AR ?= ar
OBJS = pipeclamp.o pipeclamp_planner.o pipeclamp_drive.o pipeclamp_sweep.o pipeclamp_kernels.o

all: libpipeclamp.a libpipeclamp.so example example_drive

%.o: %.c pipeclamp.h pipeclamp_drive.h pipeclamp_sweep.h pipeclamp_kernels.h
	$(CC) $(CFLAGS) -fPIC -c $< -o $@

libpipeclamp.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libpipeclamp.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

example: example.c libpipeclamp.a
	$(CC) $(CFLAGS) -o $@ example.c libpipeclamp.a -lm

example_drive: example_drive.c libpipeclamp.a
	$(CC) $(CFLAGS) -o $@ example_drive.c libpipeclamp.a -lm

check: example example_drive	./example
	./example_drive

clean:
	rm -f $(OBJS) libpipeclamp.a libpipeclamp.so example example_drive

.PHONY: all check clean
