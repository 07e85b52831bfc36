# Makefile for the pipeclamp C library, version 0.1.0 (generator pipeclamp_derive 0.2.0, design "<reference design>").
# Generated from derive/templates/Makefile.j2; do not edit. See README.md.
#   make            static library libpipeclamp.a, shared library libpipeclamp.so.0.1.0 (its SONAME
#                   libpipeclamp.so.0, with the links libpipeclamp.so.0 and libpipeclamp.so), the examples
#   make check      build and run the examples
#   make install    headers to $(DESTDIR)$(INCLUDEDIR), libraries to $(DESTDIR)$(LIBDIR), pipeclamp.pc to
#                   $(DESTDIR)$(PKGCONFIGDIR), the CMake package (pipeclampConfig.cmake, pipeclampConfigVersion.cmake)
#                   to $(DESTDIR)$(CMAKEDIR); PREFIX (default /usr/local) and DESTDIR (staging) as usual
#   make uninstall  remove what make install installed (same PREFIX and DESTDIR)
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra
AR ?= ar
INSTALL ?= install
PREFIX ?= /usr/local
INCLUDEDIR ?= $(PREFIX)/include/pipeclamp
LIBDIR ?= $(PREFIX)/lib
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
CMAKEDIR ?= $(LIBDIR)/cmake/pipeclamp
VERSION = 0.1.0
SONAME = libpipeclamp.so.0
SHARED = libpipeclamp.so.$(VERSION)
OBJS = pipeclamp.o pipeclamp_planner.o pipeclamp_drive.o pipeclamp_sweep.o pipeclamp_kernels.o pipeclamp_kernels_hands.o
HEADERS = pipeclamp.h pipeclamp_drive.h pipeclamp_sweep.h
LIBS = libpipeclamp.a $(SHARED) $(SONAME) libpipeclamp.so

all: $(LIBS) example example_drive

%.o: %.c pipeclamp.h pipeclamp_drive.h pipeclamp_sweep.h pipeclamp_kernels.h pipeclamp_kernels_hands.h
	$(CC) $(CFLAGS) -fPIC -c $< -o $@

libpipeclamp.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

$(SHARED): $(OBJS)
	$(CC) -shared -Wl,-soname,$(SONAME) -o $@ $(OBJS) -lm

$(SONAME): $(SHARED)
	ln -sf $(SHARED) $@

libpipeclamp.so: $(SONAME)
	ln -sf $(SONAME) $@

example: example.c libpipeclamp.a
	$(CC) $(CFLAGS) -o $@ example.c libpipeclamp.a -lm

example_drive: example_drive.c libpipeclamp.a
	$(CC) $(CFLAGS) -o $@ example_drive.c libpipeclamp.a -lm

check: example example_drive
	./example
	./example_drive

install: $(LIBS)
	$(INSTALL) -d "$(DESTDIR)$(INCLUDEDIR)" "$(DESTDIR)$(LIBDIR)" "$(DESTDIR)$(PKGCONFIGDIR)" "$(DESTDIR)$(CMAKEDIR)"
	$(INSTALL) -m 644 $(HEADERS) "$(DESTDIR)$(INCLUDEDIR)"
	$(INSTALL) -m 644 libpipeclamp.a "$(DESTDIR)$(LIBDIR)"
	$(INSTALL) -m 755 $(SHARED) "$(DESTDIR)$(LIBDIR)"
	ln -sf $(SHARED) "$(DESTDIR)$(LIBDIR)/$(SONAME)"
	ln -sf $(SONAME) "$(DESTDIR)$(LIBDIR)/libpipeclamp.so"
	sed -e 's|@PIPECLAMP_PREFIX@|$(PREFIX)|g' -e 's|@PIPECLAMP_LIBDIR@|$(LIBDIR)|g' \
	    -e 's|@PIPECLAMP_INCLUDEDIR@|$(INCLUDEDIR)|g' pipeclamp.pc.in > "$(DESTDIR)$(PKGCONFIGDIR)/pipeclamp.pc"
	chmod 644 "$(DESTDIR)$(PKGCONFIGDIR)/pipeclamp.pc"
	sed -e 's|@PIPECLAMP_LIBDIR@|$(LIBDIR)|g' -e 's|@PIPECLAMP_INCLUDEDIR@|$(INCLUDEDIR)|g' \
	    pipeclampConfig.cmake.in > "$(DESTDIR)$(CMAKEDIR)/pipeclampConfig.cmake"
	chmod 644 "$(DESTDIR)$(CMAKEDIR)/pipeclampConfig.cmake"
	$(INSTALL) -m 644 pipeclampConfigVersion.cmake.in "$(DESTDIR)$(CMAKEDIR)/pipeclampConfigVersion.cmake"

uninstall:
	for h in $(HEADERS); do rm -f "$(DESTDIR)$(INCLUDEDIR)/$$h"; done
	for f in libpipeclamp.a $(SHARED) $(SONAME) libpipeclamp.so; do rm -f "$(DESTDIR)$(LIBDIR)/$$f"; done
	rm -f "$(DESTDIR)$(PKGCONFIGDIR)/pipeclamp.pc"
	rm -f "$(DESTDIR)$(CMAKEDIR)/pipeclampConfig.cmake" "$(DESTDIR)$(CMAKEDIR)/pipeclampConfigVersion.cmake"
	rmdir "$(DESTDIR)$(INCLUDEDIR)" 2>/dev/null || true
	rmdir "$(DESTDIR)$(CMAKEDIR)" 2>/dev/null || true

clean:
	rm -f $(OBJS) $(LIBS) example example_drive

.PHONY: all check install uninstall clean
