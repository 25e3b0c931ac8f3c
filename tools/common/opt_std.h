/*
 * opt_std.h - OPT_CUSTOM parsers for the C++ tools (mdq-board, mdq-detect, mdq-verify):
 * opt_text stores the value in the std::string at o->dest; opt_input appends it to the
 * std::vector<std::string> at o->dest (a positional entry that collects every input).
 * Both take any value (0). opt_error_reason: the one-line reason of a failed opt_parse
 * (e.status not OPT_OK / OPT_HELP_REQUESTED), without the program name.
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

inline std::string opt_error_reason(const opt_error &e)
{
    switch (e.status) {
    case OPT_E_NO_VALUE: return std::string("option ") + e.arg + " needs a value";
    case OPT_E_BAD_VALUE: return e.why;
    case OPT_E_POSITIONAL: return std::string("unexpected argument '") + e.arg + "'";
    default: return std::string("unknown option '") + e.arg + "'";
    }
}

#endif
