// Compatibility shim so LAMMPS 29Sep2021 headers compile against Debian's fmt 9.
//
// liblammps-dev does not ship the fmt headers that pointers.h includes, and
// Debian's libfmt-dev (fmt 9) has no fmt::make_args_checked, which the
// headers name in their variadic formatting templates.  The shim is found
// first on the include path.  Those templates must never be instantiated by
// plugin code: liblammps carries fmt 7 (namespace fmt::v7_lmp) and does not
// export fmt 9 types, so plugin code passes std::string to Error/utils calls.
#ifndef LUCY_FMT_COMPAT_FORMAT_H
#define LUCY_FMT_COMPAT_FORMAT_H

#ifndef FMT_HEADER_ONLY
#define FMT_HEADER_ONLY
#endif
#include_next <fmt/format.h>

namespace fmt {
template <typename... Args, typename S>
inline auto make_args_checked(const S &, const Args &...args)
{
  return make_format_args(args...);
}
}    // namespace fmt

#endif
