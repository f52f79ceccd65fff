/* A minimal native FMI 2.0 co-simulation host: loads one FMU's shared library, instantiates it,
 * initializes it with its start values, steps it and frees it, then exits. Used to measure how
 * often a native host fails at process exit with a pythonfmu FMU (benchmarks/native_host_exit.py).
 *
 *   fmi2_host <unzipped FMU folder> <model identifier> <guid> <steps> <step size> [nofree]
 *
 * With `nofree` it exits without fmi2Terminate and fmi2FreeInstance (a host that leaves the
 * instance to the process exit).
 */
#include "fmi2_api.h"

#define LOAD(type, name) type name = (type)fmi2_symbol(lib, #name);

int main(int argc, char **argv) {
    if (argc != 6 && argc != 7) { fprintf(stderr, "usage: %s folder model guid steps step [nofree]\n", argv[0]); return 2; }
    int free_instance = argc == 6;
    char path[4096], uri[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    LOAD(Instantiate, fmi2Instantiate)
    LOAD(Setup, fmi2SetupExperiment)
    LOAD(Call, fmi2EnterInitializationMode)
    LOAD(Call, fmi2ExitInitializationMode)
    LOAD(DoStep, fmi2DoStep)
    LOAD(Call, fmi2Terminate)
    LOAD(Free, fmi2FreeInstance)
    Callbacks callbacks = {fmi2_logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("host", 1, argv[3], uri, &callbacks, 0, 0);
    if (!c) { fprintf(stderr, "instantiation failed\n"); return 3; }
    int steps = atoi(argv[4]);
    double h = atof(argv[5]);
    if (fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) > 1 || fmi2EnterInitializationMode(c) > 1 ||
        fmi2ExitInitializationMode(c) > 1) { fprintf(stderr, "initialization failed\n"); return 4; }
    for (int i = 0; i < steps; i++) {
        if (fmi2DoStep(c, i * h, h, 1) > 1) { fprintf(stderr, "step %d failed\n", i); return 5; }
    }
    if (free_instance) {
        fmi2Terminate(c);
        fmi2FreeInstance(c);
    }
    printf("done %d steps\n", steps);
    fflush(stdout);
    return 0;
}
