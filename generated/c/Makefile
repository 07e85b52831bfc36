# Makefile for the pipeclamp C library, version 0.1.0 (generator pipeclamp_derive 0.2.0, design "<reference design>").
# Generated from derive/templates/Makefile.j2; do not edit. See README.md.
#   make            static library libpipeclamp.a, shared library libpipeclamp.so, the examples
#   make check      build and run the examples
#   make install    headers to $(DESTDIR)$(INCLUDEDIR), libraries to $(DESTDIR)$(LIBDIR), pipeclamp.pc to
#                   $(DESTDIR)$(PKGCONFIGDIR); PREFIX (default /usr/local) and DESTDIR (staging) as usual
#   make uninstall  remove what make install installed (same PREFIX and DESTDIR)
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra
AR ?= ar
INSTALL ?= install
PREFIX ?= /usr/local
INCLUDEDIR ?= $(PREFIX)/include/pipeclamp
LIBDIR ?= $(PREFIX)/lib
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
OBJS = pipeclamp.o pipeclamp_planner.o pipeclamp_drive.o pipeclamp_sweep.o pipeclamp_kernels.o pipeclamp_kernels_hands.o
HEADERS = pipeclamp.h pipeclamp_drive.h pipeclamp_sweep.h
LIBS = libpipeclamp.a libpipeclamp.so

all: $(LIBS) example example_drive

%.o: %.c pipeclamp.h pipeclamp_drive.h pipeclamp_sweep.h pipeclamp_kernels.h pipeclamp_kernels_hands.h
	$(CC) $(CFLAGS) -fPIC -c $< -o $@

libpipeclamp.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

libpipeclamp.so: $(OBJS)
	$(CC) -shared -o $@ $(OBJS) -lm

example: example.c libpipeclamp.a
	$(CC) $(CFLAGS) -o $@ example.c libpipeclamp.a -lm

example_drive: example_drive.c libpipeclamp.a
	$(CC) $(CFLAGS) -o $@ example_drive.c libpipeclamp.a -lm

check: example example_drive
	./example
	./example_drive

install: $(LIBS)
	$(INSTALL) -d "$(DESTDIR)$(INCLUDEDIR)" "$(DESTDIR)$(LIBDIR)" "$(DESTDIR)$(PKGCONFIGDIR)"
	$(INSTALL) -m 644 $(HEADERS) "$(DESTDIR)$(INCLUDEDIR)"
	$(INSTALL) -m 644 libpipeclamp.a "$(DESTDIR)$(LIBDIR)"
	$(INSTALL) -m 755 libpipeclamp.so "$(DESTDIR)$(LIBDIR)"
	sed -e 's|@PIPECLAMP_PREFIX@|$(PREFIX)|g' -e 's|@PIPECLAMP_LIBDIR@|$(LIBDIR)|g' \
	    -e 's|@PIPECLAMP_INCLUDEDIR@|$(INCLUDEDIR)|g' pipeclamp.pc.in > "$(DESTDIR)$(PKGCONFIGDIR)/pipeclamp.pc"
	chmod 644 "$(DESTDIR)$(PKGCONFIGDIR)/pipeclamp.pc"

uninstall:
	for h in $(HEADERS); do rm -f "$(DESTDIR)$(INCLUDEDIR)/$$h"; done
	rm -f "$(DESTDIR)$(LIBDIR)/libpipeclamp.a" "$(DESTDIR)$(LIBDIR)/libpipeclamp.so"
	rm -f "$(DESTDIR)$(PKGCONFIGDIR)/pipeclamp.pc"
	rmdir "$(DESTDIR)$(INCLUDEDIR)" 2>/dev/null || true

clean:
	rm -f $(OBJS) $(LIBS) example example_drive

.PHONY: all check install uninstall clean
