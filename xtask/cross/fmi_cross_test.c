/*
 * fmi_cross_test: drives one Co-Simulation binary (VehicleCargo's, RoadProfile's,
 * ValveController's), through FMI 2.0 or FMI 3.0, through the standard call sequence and prints
 * its outputs, so that a cross-built binary and the linux64 .so (this file built with gcc,
 * dlopen) can be compared number for number by `cargo xtask test`
 * (xtask/src/tasks/cross/emulated.rs): the win64 DLL (this file built with
 * x86_64-w64-mingw32-gcc, run under wine, LoadLibrary) and the aarch64 .so (built with
 * aarch64-linux-gnu-gcc, run under qemu-aarch64, dlopen).
 *
 * usage: fmi_cross_test STANDARD BINARY GUID INPUT_VRS OUTPUT_VRS [OFFSET]
 *   STANDARD    2 or 3: which standard's functions drive the binary
 *   BINARY      the FMU's binary, extracted from the packed FMU
 *   GUID        the guid (FMI 2.0) or instantiationToken (FMI 3.0) of its modelDescription.xml
 *   INPUT_VRS   the value references of the Real inputs to drive (q1..q4 for VehicleCargo),
 *               comma separated, at most 16
 *   OUTPUT_VRS  the value references of the outputs to print, comma separated
 *   OFFSET      what every input's sine swings around (0 when left out; RoadProfile's speed
 *               must stay positive)
 *
 * stdout: "check NAME" for every check passed, one "y K T V1 V2 ..." line per communication
 * step (every number %.17g), then "done". Log messages go to stderr. Exit code 0 when every
 * check passed, 1 otherwise (with the reason on stderr).
 *
 * The run is written once against `Api`, a table of the calls it makes; `fmi2_api` and
 * `fmi3_api` fill it from the two standards' functions (their statuses agree: FMI_OK 0, Error 3).
 *
 * The inputs are sines computed by plain arithmetic (det_sin), not by the C library's sin, so
 * both builds feed the FMU bit-identical inputs whatever their libm.
 */
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf in the mingw build: %.17g round-trips */

#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE library_t;
static library_t open_library(const char *path) { return LoadLibraryA(path); }
static void *library_symbol(library_t library, const char *name) {
    FARPROC function = GetProcAddress(library, name);
    void *address;
    memcpy(&address, &function, sizeof address);
    return address;
}
static void close_library(library_t library) { FreeLibrary(library); }
static void print_load_error(const char *path) {
    fprintf(stderr, "FAIL: LoadLibrary(%s) failed, GetLastError() = %lu\n", path,
            (unsigned long)GetLastError());
}
#else
#include <dlfcn.h>
typedef void *library_t;
static library_t open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *library_symbol(library_t library, const char *name) { return dlsym(library, name); }
static void close_library(library_t library) { dlclose(library); }
static void print_load_error(const char *path) {
    fprintf(stderr, "FAIL: dlopen(%s) failed: %s\n", path, dlerror());
}
#endif

/* ---- what the run needs of either standard ---- */
typedef unsigned int ValueReference; /* fmi2ValueReference and fmi3ValueReference alike */
enum { FMI_OK = 0, FMI_ERROR = 3 };          /* fmi2Status and fmi3Status alike */

/* What the logger has seen, per instance (its component environment). */
typedef struct {
    int errors;
    int illegal_sequence; /* messages that say "illegal call sequence" */
} LogCount;

static void count_message(LogCount *count, int status, const char *text) {
    if (!count) return;
    if (status == FMI_ERROR) count->errors++;
    if (strstr(text, "illegal call sequence")) count->illegal_sequence++;
}

typedef struct {
    const char *version; /* what fmiXGetVersion must return */
    int n_required;      /* functions that must be exported */
    const char *const *required;
    int (*resolve)(library_t library);
    void *(*instantiate)(const char *name, const char *guid, LogCount *log);
    int (*initialize)(void *c, const ValueReference *vrs, size_t n, const double *values);
    int (*set_real)(void *c, const ValueReference *vrs, size_t n, const double *values);
    int (*get_real)(void *c, const ValueReference *vrs, size_t n, double *values);
    int (*do_step)(void *c, double t, double h);
    int (*get_state)(void *c, void **state);
    int (*set_state)(void *c, void *state);
    int (*free_state)(void *c, void **state);
    int (*state_size)(void *c, void *state, size_t *size);
    int (*serialize)(void *c, void *state, unsigned char *bytes, size_t size);
    int (*deserialize)(void *c, const unsigned char *bytes, size_t size, void **state);
    int (*terminate)(void *c);
    int (*reset)(void *c);
    void (*free_instance)(void *c);
    const char *(*get_version)(void);
} Api;

#define RESOLVE(ret, name, args)                                                                 \
    {                                                                                            \
        void *address = library_symbol(library, #name);                                          \
        if (!address) return 0;                                                                  \
        memcpy(&name##_, &address, sizeof address);                                              \
    }
#define DECLARE(ret, name, args) static ret(*name##_) args;

static const char *const RESOURCES_URI = "file:///nonexistent/resources";

/* ---- FMI 2.0 (fmi2TypesPlatform.h, fmi2FunctionTypes.h) ---- */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef int fmi2Status;
enum { fmi2CoSimulation = 1 };

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* The 34 functions of the Co-Simulation API: every one must be exported. */
static const char *const FMI2_FUNCTIONS[] = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
};

#define FMI2_CALLED(X)                                                                           \
    X(const char *, fmi2GetTypesPlatform, (void))                                                \
    X(const char *, fmi2GetVersion, (void))                                                      \
    X(fmi2Component, fmi2Instantiate,                                                           \
      (fmi2String, int, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean,      \
       fmi2Boolean))                                                                             \
    X(void, fmi2FreeInstance, (fmi2Component))                                                   \
    X(fmi2Status, fmi2SetupExperiment,                                                           \
      (fmi2Component, fmi2Boolean, double, double, fmi2Boolean, double))                         \
    X(fmi2Status, fmi2EnterInitializationMode, (fmi2Component))                                  \
    X(fmi2Status, fmi2ExitInitializationMode, (fmi2Component))                                  \
    X(fmi2Status, fmi2Terminate, (fmi2Component))                                                \
    X(fmi2Status, fmi2Reset, (fmi2Component))                                                    \
    X(fmi2Status, fmi2GetReal, (fmi2Component, const ValueReference *, size_t, double *))       \
    X(fmi2Status, fmi2SetReal, (fmi2Component, const ValueReference *, size_t, const double *)) \
    X(fmi2Status, fmi2GetFMUstate, (fmi2Component, void **))                                    \
    X(fmi2Status, fmi2SetFMUstate, (fmi2Component, void *))                                      \
    X(fmi2Status, fmi2FreeFMUstate, (fmi2Component, void **))                                   \
    X(fmi2Status, fmi2SerializedFMUstateSize, (fmi2Component, void *, size_t *))                 \
    X(fmi2Status, fmi2SerializeFMUstate, (fmi2Component, void *, char *, size_t))                \
    X(fmi2Status, fmi2DeSerializeFMUstate, (fmi2Component, const char *, size_t, void **))       \
    X(fmi2Status, fmi2DoStep, (fmi2Component, double, double, fmi2Boolean))

FMI2_CALLED(DECLARE)

static int fmi2_resolve(library_t library) {
    FMI2_CALLED(RESOLVE)
    return 1;
}

static void fmi2_logger(fmi2ComponentEnvironment environment, fmi2String instance,
                        fmi2Status status, fmi2String category, fmi2String message, ...) {
    char text[2048];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null)", args);
    va_end(args);
    fprintf(stderr, "log [%s] status %d %s: %s\n", instance ? instance : "(null)", status,
            category ? category : "(null)", text);
    count_message((LogCount *)environment, status, text);
}

/* The callbacks outlive their instance (FMI 2.0 keeps the pointer): one set per instance the
 * run makes, three. */
#define MAX_INSTANCES 3
static fmi2CallbackFunctions fmi2_callbacks[MAX_INSTANCES];

static void *fmi2_instantiate(const char *name, const char *guid, LogCount *log) {
    static int used = 0;
    if (used == MAX_INSTANCES) {
        fprintf(stderr, "FAIL: more than %d instances\n", MAX_INSTANCES);
        return NULL;
    }
    fmi2CallbackFunctions *callbacks = &fmi2_callbacks[used++];
    *callbacks = (fmi2CallbackFunctions){fmi2_logger, calloc, free, NULL, log};
    return fmi2Instantiate_(name, fmi2CoSimulation, guid, RESOURCES_URI, callbacks, 0, 0);
}

static int fmi2_initialize(void *c, const ValueReference *vrs, size_t n, const double *values) {
    int s = fmi2SetupExperiment_(c, 0, 0.0, 0.0, 0, 0.0);
    if (s == FMI_OK) s = fmi2EnterInitializationMode_(c);
    if (s == FMI_OK) s = fmi2SetReal_(c, vrs, n, values);
    return s == FMI_OK ? fmi2ExitInitializationMode_(c) : s;
}

static int fmi2_set_real(void *c, const ValueReference *vrs, size_t n, const double *values) {
    return fmi2SetReal_(c, vrs, n, values);
}
static int fmi2_get_real(void *c, const ValueReference *vrs, size_t n, double *values) {
    return fmi2GetReal_(c, vrs, n, values);
}
static int fmi2_do_step(void *c, double t, double h) { return fmi2DoStep_(c, t, h, 1); }
static int fmi2_get_state(void *c, void **state) { return fmi2GetFMUstate_(c, state); }
static int fmi2_set_state(void *c, void *state) { return fmi2SetFMUstate_(c, state); }
static int fmi2_free_state(void *c, void **state) { return fmi2FreeFMUstate_(c, state); }
static int fmi2_state_size(void *c, void *state, size_t *size) {
    return fmi2SerializedFMUstateSize_(c, state, size);
}
static int fmi2_serialize(void *c, void *state, unsigned char *bytes, size_t size) {
    return fmi2SerializeFMUstate_(c, state, (char *)bytes, size);
}
static int fmi2_deserialize(void *c, const unsigned char *bytes, size_t size, void **state) {
    return fmi2DeSerializeFMUstate_(c, (const char *)bytes, size, state);
}
static int fmi2_terminate(void *c) { return fmi2Terminate_(c); }
static int fmi2_reset(void *c) { return fmi2Reset_(c); }
static void fmi2_free_instance(void *c) { fmi2FreeInstance_(c); }
static const char *fmi2_get_version(void) { return fmi2GetVersion_(); }

static const Api fmi2_api = {
    "2.0", sizeof FMI2_FUNCTIONS / sizeof FMI2_FUNCTIONS[0], FMI2_FUNCTIONS, fmi2_resolve,
    fmi2_instantiate, fmi2_initialize, fmi2_set_real, fmi2_get_real, fmi2_do_step,
    fmi2_get_state, fmi2_set_state, fmi2_free_state, fmi2_state_size, fmi2_serialize,
    fmi2_deserialize, fmi2_terminate, fmi2_reset, fmi2_free_instance, fmi2_get_version,
};

/* ---- FMI 3.0 Co-Simulation (fmi3PlatformTypes.h, fmi3FunctionTypes.h) ---- */
typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef const char *fmi3String;
typedef int fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String,
                                       fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, double, bool, bool, bool,
                                               bool, bool *, double *);

/* What this program calls, and the rest of the Co-Simulation functions the export list has
 * (every cross-built binary's full list is checked statically, xtask/src/tasks/cross/). */
static const char *const FMI3_FUNCTIONS[] = {
    "fmi3GetVersion", "fmi3InstantiateCoSimulation", "fmi3FreeInstance",
    "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset",
    "fmi3GetFloat64", "fmi3SetFloat64", "fmi3GetFMUState", "fmi3SetFMUState",
    "fmi3FreeFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState", "fmi3DoStep", "fmi3EnterStepMode", "fmi3GetOutputDerivatives",
    "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative", "fmi3SetDebugLogging",
};

#define FMI3_CALLED(X)                                                                           \
    X(const char *, fmi3GetVersion, (void))                                                      \
    X(fmi3Instance, fmi3InstantiateCoSimulation,                                                \
      (fmi3String, fmi3String, fmi3String, bool, bool, bool, bool, const ValueReference *,       \
       size_t, fmi3InstanceEnvironment, fmi3LogMessageCallback,                                  \
       fmi3IntermediateUpdateCallback))                                                          \
    X(void, fmi3FreeInstance, (fmi3Instance))                                                    \
    X(fmi3Status, fmi3EnterInitializationMode, (fmi3Instance, bool, double, double, bool, double)) \
    X(fmi3Status, fmi3ExitInitializationMode, (fmi3Instance))                                    \
    X(fmi3Status, fmi3Terminate, (fmi3Instance))                                                 \
    X(fmi3Status, fmi3Reset, (fmi3Instance))                                                     \
    X(fmi3Status, fmi3GetFloat64,                                                                \
      (fmi3Instance, const ValueReference *, size_t, double *, size_t))                          \
    X(fmi3Status, fmi3SetFloat64,                                                                \
      (fmi3Instance, const ValueReference *, size_t, const double *, size_t))                    \
    X(fmi3Status, fmi3GetFMUState, (fmi3Instance, void **))                                      \
    X(fmi3Status, fmi3SetFMUState, (fmi3Instance, void *))                                       \
    X(fmi3Status, fmi3FreeFMUState, (fmi3Instance, void **))                                     \
    X(fmi3Status, fmi3SerializedFMUStateSize, (fmi3Instance, void *, size_t *))                  \
    X(fmi3Status, fmi3SerializeFMUState, (fmi3Instance, void *, uint8_t *, size_t))              \
    X(fmi3Status, fmi3DeserializeFMUState, (fmi3Instance, const uint8_t *, size_t, void **))     \
    X(fmi3Status, fmi3DoStep,                                                                    \
      (fmi3Instance, double, double, bool, bool *, bool *, bool *, double *))

FMI3_CALLED(DECLARE)

static int fmi3_resolve(library_t library) {
    FMI3_CALLED(RESOLVE)
    return 1;
}

static void fmi3_logger(fmi3InstanceEnvironment environment, fmi3Status status,
                        fmi3String category, fmi3String message) {
    /* FMI 3.0 messages are plain text: no format to expand. */
    const char *text = message ? message : "(null)";
    fprintf(stderr, "log status %d %s: %s\n", status, category ? category : "(null)", text);
    count_message((LogCount *)environment, status, text);
}

static void *fmi3_instantiate(const char *name, const char *token, LogCount *log) {
    return fmi3InstantiateCoSimulation_(name, token, "/nonexistent/resources/", false, false,
                                        false, false, NULL, 0, log, fmi3_logger, NULL);
}

static int fmi3_initialize(void *c, const ValueReference *vrs, size_t n, const double *values) {
    int s = fmi3EnterInitializationMode_(c, false, 0.0, 0.0, false, 0.0);
    if (s == FMI_OK) s = fmi3SetFloat64_(c, vrs, n, values, n);
    return s == FMI_OK ? fmi3ExitInitializationMode_(c) : s;
}

static int fmi3_set_real(void *c, const ValueReference *vrs, size_t n, const double *values) {
    return fmi3SetFloat64_(c, vrs, n, values, n);
}
static int fmi3_get_real(void *c, const ValueReference *vrs, size_t n, double *values) {
    return fmi3GetFloat64_(c, vrs, n, values, n);
}
static int fmi3_do_step(void *c, double t, double h) {
    bool event = true, terminate = true, early = true;
    double last = -1.0;
    int s = fmi3DoStep_(c, t, h, true, &event, &terminate, &early, &last);
    /* A full step: no event to handle, no early return, and it ended where it was asked to. */
    return s == FMI_OK && (event || terminate || early || last != t + h) ? FMI_ERROR : s;
}
static int fmi3_get_state(void *c, void **state) { return fmi3GetFMUState_(c, state); }
static int fmi3_set_state(void *c, void *state) { return fmi3SetFMUState_(c, state); }
static int fmi3_free_state(void *c, void **state) { return fmi3FreeFMUState_(c, state); }
static int fmi3_state_size(void *c, void *state, size_t *size) {
    return fmi3SerializedFMUStateSize_(c, state, size);
}
static int fmi3_serialize(void *c, void *state, unsigned char *bytes, size_t size) {
    return fmi3SerializeFMUState_(c, state, bytes, size);
}
static int fmi3_deserialize(void *c, const unsigned char *bytes, size_t size, void **state) {
    return fmi3DeserializeFMUState_(c, bytes, size, state);
}
static int fmi3_terminate(void *c) { return fmi3Terminate_(c); }
static int fmi3_reset(void *c) { return fmi3Reset_(c); }
static void fmi3_free_instance(void *c) { fmi3FreeInstance_(c); }
static const char *fmi3_get_version(void) { return fmi3GetVersion_(); }

static const Api fmi3_api = {
    "3.0", sizeof FMI3_FUNCTIONS / sizeof FMI3_FUNCTIONS[0], FMI3_FUNCTIONS, fmi3_resolve,
    fmi3_instantiate, fmi3_initialize, fmi3_set_real, fmi3_get_real, fmi3_do_step,
    fmi3_get_state, fmi3_set_state, fmi3_free_state, fmi3_state_size, fmi3_serialize,
    fmi3_deserialize, fmi3_terminate, fmi3_reset, fmi3_free_instance, fmi3_get_version,
};

#undef RESOLVE
#undef DECLARE

/* ---- the run ---- */
#define STEPS 400
#define STEP_SIZE 0.0025
#define SAVE_AT 200     /* steps done when the FMU state is saved */
#define REPLAY 50       /* steps replayed from the saved state */
#define MAX_OUTPUTS 64

static const Api *fmi;
static int failures = 0;

#define CHECK(condition, ...)                                                                    \
    do {                                                                                         \
        if (condition) {                                                                         \
            printf("check ");                                                                    \
            printf(__VA_ARGS__);                                                                 \
            printf("\n");                                                                        \
        } else {                                                                                 \
            fprintf(stderr, "FAIL: ");                                                           \
            fprintf(stderr, __VA_ARGS__);                                                        \
            fprintf(stderr, " (line %d)\n", __LINE__);                                           \
            failures++;                                                                          \
        }                                                                                        \
    } while (0)

/* sin by range reduction and a Taylor series in plain IEEE arithmetic: the same bits on every
 * platform (the C libraries' sin may differ in the last bit). */
static double det_sin(double x) {
    const double pi = 3.14159265358979311600;
    double k = floor(x / (2.0 * pi) + 0.5);
    double r = x - k * (2.0 * pi); /* in [-pi, pi] */
    double r2 = r * r, term = r, sum = r;
    for (int n = 1; n <= 15; n++) {
        term = -term * r2 / ((2.0 * n) * (2.0 * n + 1.0));
        sum += term;
    }
    return sum;
}

#define MAX_INPUTS 16

static ValueReference inputs[MAX_INPUTS];
static size_t n_inputs = 0;
static double input_offset = 0.0;

/* The inputs: sines of different frequency and phase, 0.01 in the input's unit (10 mm of road),
 * around input_offset. */
static void road(double t, double q[MAX_INPUTS]) {
    static const double frequency[4] = {1.5, 1.7, 2.3, 2.9};
    static const double phase[4] = {0.0, 0.3, 0.6, 0.9};
    const double pi = 3.14159265358979311600;
    for (size_t i = 0; i < n_inputs; i++)
        q[i] = input_offset + 0.01 * det_sin(2.0 * pi * frequency[i % 4] * t + phase[i % 4] + 0.2 * (double)(i / 4));
}

static ValueReference outputs[MAX_OUTPUTS];
static size_t n_outputs = 0;

/* One communication step from step k: set the road, step, read the outputs into y. */
static int step(void *c, int k, double y[]) {
    double q[MAX_INPUTS];
    double t = k * STEP_SIZE;
    road(t, q);
    if (fmi->set_real(c, inputs, n_inputs, q) != FMI_OK) return 0;
    if (fmi->do_step(c, t, STEP_SIZE) != FMI_OK) return 0;
    return fmi->get_real(c, outputs, n_outputs, y) == FMI_OK;
}

static void print_row(int k, const double y[]) {
    printf("y %d %.17g", k + 1, (k + 1) * STEP_SIZE);
    for (size_t j = 0; j < n_outputs; j++) printf(" %.17g", y[j]);
    printf("\n");
}

/* Replays REPLAY steps from step SAVE_AT and compares them bit for bit with `expected`. */
static int replay_matches(void *c, double expected[][MAX_OUTPUTS]) {
    double y[MAX_OUTPUTS];
    for (int r = 0; r < REPLAY; r++) {
        if (!step(c, SAVE_AT + r, y)) return 0;
        if (memcmp(y, expected[r], n_outputs * sizeof(double)) != 0) return 0;
    }
    return 1;
}

static size_t parse_vrs(const char *text, ValueReference *vrs, size_t capacity) {
    size_t n = 0;
    const char *p = text;
    while (*p && n < capacity) {
        char *end;
        unsigned long value = strtoul(p, &end, 10);
        if (end == p) return 0;
        vrs[n++] = (ValueReference)value;
        p = *end == ',' ? end + 1 : end;
        if (*end != ',' && *end != '\0') return 0;
    }
    return *p ? 0 : n;
}

int main(int argc, char **argv) {
    if ((argc != 6 && argc != 7) || (strcmp(argv[1], "2") != 0 && strcmp(argv[1], "3") != 0)) {
        fprintf(stderr, "usage: %s 2|3 BINARY GUID INPUT_VRS OUTPUT_VRS [OFFSET]\n", argv[0]);
        return 2;
    }
    if (argc == 7) {
        char *end;
        input_offset = strtod(argv[6], &end);
        if (end == argv[6] || *end != '\0' || !isfinite(input_offset)) {
            fprintf(stderr, "FAIL: bad offset %s\n", argv[6]);
            return 2;
        }
    }
    fmi = argv[1][0] == '2' ? &fmi2_api : &fmi3_api;
    const char *path = argv[2], *guid = argv[3];
    if ((n_inputs = parse_vrs(argv[4], inputs, MAX_INPUTS)) == 0 ||
        (n_outputs = parse_vrs(argv[5], outputs, MAX_OUTPUTS)) == 0) {
        fprintf(stderr, "FAIL: bad value references %s / %s\n", argv[4], argv[5]);
        return 2;
    }

    library_t library = open_library(path);
    if (!library) {
        print_load_error(path);
        return 1;
    }
    int found = 0;
    for (int i = 0; i < fmi->n_required; i++) {
        if (library_symbol(library, fmi->required[i]))
            found++;
        else
            fprintf(stderr, "FAIL: %s is not exported\n", fmi->required[i]);
    }
    CHECK(found == fmi->n_required, "all %d FMI %s functions exported", found, fmi->version);
    if (found != fmi->n_required || !fmi->resolve(library)) return 1;

    if (fmi == &fmi2_api)
        CHECK(strcmp(fmi2GetTypesPlatform_(), "default") == 0, "fmi2GetTypesPlatform = default");
    CHECK(strcmp(fmi->get_version(), fmi->version) == 0, "the version is %s", fmi->version);

    LogCount log_main = {0, 0}, log_wrong = {0, 0}, log_second = {0, 0};

    void *wrong = fmi->instantiate("wrong-guid", "{not-the-guid}", &log_wrong);
    CHECK(wrong == NULL && log_wrong.errors == 1, "a wrong GUID is refused with an error message");
    if (wrong) fmi->free_instance(wrong);

    void *c = fmi->instantiate("vehicle", guid, &log_main);
    CHECK(c != NULL, "instantiated with the modelDescription GUID");
    if (!c) return 1;

    /* An illegal call: no step before initialization. */
    int status = fmi->do_step(c, 0.0, STEP_SIZE);
    CHECK(status == FMI_ERROR, "a step before initialization is an error (got %d)", status);
    CHECK(log_main.illegal_sequence >= 1, "the illegal call is logged as an illegal call sequence");
    CHECK(fmi->reset(c) == FMI_OK, "reset after the error");

    double q[MAX_INPUTS];
    road(0.0, q);
    CHECK(fmi->initialize(c, inputs, n_inputs, q) == FMI_OK, "initialized with the first inputs");
    if (failures) return 1;

    static double replayed[REPLAY][MAX_OUTPUTS];
    double y[MAX_OUTPUTS];
    void *saved = NULL, *restored = NULL;
    unsigned char *bytes = NULL;
    size_t size = 0;
    for (int k = 0; k < STEPS; k++) {
        if (k == SAVE_AT) {
            CHECK(fmi->get_state(c, &saved) == FMI_OK && saved, "FMU state got at step %d", k);
            CHECK(fmi->state_size(c, saved, &size) == FMI_OK && size > 0, "serialized size");
            bytes = (unsigned char *)malloc(size);
            CHECK(bytes && fmi->serialize(c, saved, bytes, size) == FMI_OK, "serialized (%d bytes)",
                  (int)size);
            if (failures) return 1;
        }
        if (!step(c, k, y)) {
            fprintf(stderr, "FAIL: step %d failed\n", k);
            return 1;
        }
        print_row(k, y);
        if (k >= SAVE_AT && k < SAVE_AT + REPLAY) memcpy(replayed[k - SAVE_AT], y, sizeof y);
        if (k == SAVE_AT + REPLAY - 1) {
            /* Back to the saved state, then to the deserialized one: the same steps again. */
            CHECK(fmi->set_state(c, saved) == FMI_OK, "FMU state set");
            CHECK(replay_matches(c, replayed), "steps after setting the state repeat bit for bit");
            CHECK(fmi->deserialize(c, bytes, size, &restored) == FMI_OK && restored, "deserialized");
            CHECK(fmi->set_state(c, restored) == FMI_OK, "deserialized FMU state set");
            CHECK(replay_matches(c, replayed),
                  "steps after the deserialized state repeat bit for bit");

            /* The serialized state continues identically in another instance. */
            void *other = fmi->instantiate("other", guid, &log_second);
            void *foreign = NULL;
            int ok = other && fmi->initialize(other, inputs, n_inputs, q) == FMI_OK &&
                     fmi->deserialize(other, bytes, size, &foreign) == FMI_OK &&
                     fmi->set_state(other, foreign) == FMI_OK && replay_matches(other, replayed);
            CHECK(ok && log_second.errors == 0,
                  "a second instance continues the deserialized state bit for bit");
            if (foreign) fmi->free_state(other, &foreign);
            if (other) {
                fmi->terminate(other);
                fmi->free_instance(other);
            }

            CHECK(fmi->free_state(c, &saved) == FMI_OK && saved == NULL, "FMU state freed");
            CHECK(fmi->free_state(c, &restored) == FMI_OK && restored == NULL,
                  "deserialized FMU state freed");
            free(bytes);
            if (failures) return 1;
        }
    }
    CHECK(fmi->terminate(c) == FMI_OK, "terminated");
    fmi->free_instance(c);
    CHECK(log_main.errors == 1, "exactly one error logged (the illegal call), got %d",
          log_main.errors);
    close_library(library);
    if (failures) return 1;
    printf("done\n");
    return 0;
}
