/*
 * opt_std.h - OPT_CUSTOM parsers for the C++ tools (mdq-board, mdq-detect, mdq-verify):
 * opt_text stores the value in the std::string at o->dest; opt_input appends it to the
 * std::vector<std::string> at o->dest (a positional entry that collects every input).
 * Both take any value (0).
 */
#ifndef MDQ_OPT_STD_H
#define MDQ_OPT_STD_H

#include "opt.h"

#include <string>
#include <vector>

inline int opt_text(const opt *o, const char *v, char *, size_t)
{
    *static_cast<std::string *>(o->dest) = v;
    return 0;
}

inline int opt_input(const opt *o, const char *v, char *, size_t)
{
    static_cast<std::vector<std::string> *>(o->dest)->push_back(v);
    return 0;
}

#endif
