# Stand-alone build of libmdq: nothing but cc and libm.
#   make -C lib            -> lib/libmdq.a
#   make -C lib O=/tmp/x   -> /tmp/x/libmdq.a
CC      ?= cc
AR      ?= ar
CFLAGS  ?= -O2
O       ?= .
WARN     = -std=c99 -pedantic -Wall -Wextra -Werror
SRCS     = dq.c eig.c handeye.c fs100.c status.c refine.c diagnose.c pair.c
OBJS     = $(SRCS:%.c=$(O)/%.o)

all: $(O)/libmdq.a

$(O)/libmdq.a: $(OBJS)
	$(AR) rcs $@ $(OBJS)

$(O)/%.o: %.c mdq.h
	@mkdir -p $(O)
	$(CC) $(WARN) $(CFLAGS) -c $< -o $@

clean:
	rm -f $(OBJS) $(O)/libmdq.a

.PHONY: all clean
