/* The table through which hand-written code reaches every generated function.
 * generated/scarapid_registry.c defines it; casadi_int is int and casadi_real
 * is double (codegen options in generated/MANIFEST.json). */
#ifndef SCARAPID_REGISTRY_H
#define SCARAPID_REGISTRY_H
#ifdef __cplusplus
extern "C" {
#endif

typedef int (*scarapid_eval_t)(const double** arg, double** res, int* iw, double* w, int mem);
typedef int (*scarapid_work_t)(int* sz_arg, int* sz_res, int* sz_iw, int* sz_w);

typedef struct {
  const char* name;
  scarapid_eval_t eval;
  scarapid_work_t work;
  int n_in;
  int n_out;
  const int* shape_in;  /* rows, cols per input */
  const int* shape_out; /* rows, cols per output */
} scarapid_fn;

extern const scarapid_fn scarapid_functions[];
extern const int scarapid_n_functions;

#ifdef __cplusplus
}
#endif
#endif
