/* A native FMI 2.0 co-simulation master for several FMUs, stepped from several threads.
 *
 *   fmi2_cosim <plan file> <threads> <steps> <step size> [<churn>]
 *
 * The plan file (written by benchmarks/c_host/plan.py) has one line per item:
 *   fmu <unzipped folder> <model identifier> <guid>     (instances are numbered from 0)
 *   real <instance> <value reference> <value>           (a parameter, set before initialization)
 *   bool <instance> <value reference> <0 or 1>
 *   connect <from instance> <vr> <to instance> <vr>     (Real output to Real input)
 *   output <instance> <value reference>                 (a Real printed after the last step)
 *
 * Every step, every instance gets its inputs from the outputs of the previous step, does its step
 * and publishes its outputs (all instances step on the previous step's values, as libcosim and
 * Ecos do), so the results do not depend on which thread steps which instance.
 * <threads> 0 steps everything in the main thread. <threads> N > 0 starts N worker threads, and
 * in step k instance i is stepped by worker (i + k) mod N: every instance is called from every
 * worker in turn, the way a thread pool without affinity does. With <churn> C > 0, after each
 * step k with k mod C = C - 1, worker (k / C) mod N returns (its thread exits) right after its
 * share of the step while the others carry on, in step k and the next; a new thread takes its
 * place from the next step.
 * Prints the outputs with 17 digits, the number of threads that were started and the number of
 * Python thread states the interpreter still has at the end.
 */
#define _GNU_SOURCE
#include <pthread.h>
#include <string.h>

#include "fmi2_api.h"

#define MAX 64

typedef struct {
    Instantiate instantiate;
    Setup setup;
    Call enter, exit_init, terminate;
    DoStep step;
    SetReal set_real;
    GetReal get_real;
    SetBoolean set_boolean;
    Free free_instance;
    fmi2Component c;
    unsigned in_vr[MAX], out_vr[MAX];
    int in_from[MAX]; /* index into the output slots */
    int n_in, n_out, out_base;
    double in[MAX];
} Instance;

static Instance inst[MAX];
static int n_inst;
static double slots[2][MAX * MAX]; /* outputs of the previous step (k % 2) and of this one */
static int n_workers, steps, churn;
static double h;
static int failures;

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t wake = PTHREAD_COND_INITIALIZER, finished = PTHREAD_COND_INITIALIZER;
static int current = -1, done_count, first_seen[MAX];

/* Instance i's share of step k: inputs from the previous step's outputs, the step, its outputs. */
static void advance(int i, int k) {
    Instance *m = &inst[i];
    const double *previous = slots[(k + 1) % 2];
    for (int j = 0; j < m->n_in; j++) m->in[j] = previous[m->in_from[j]];
    int set = m->n_in ? m->set_real(m->c, m->in_vr, m->n_in, m->in) : 0;
    int step = m->step(m->c, k * h, h, 1);
    int get = m->n_out ? m->get_real(m->c, m->out_vr, m->n_out, &slots[k % 2][m->out_base]) : 0;
    if (set > 1 || step > 1 || get > 1) {
        pthread_mutex_lock(&lock);
        if (failures++ < 5) fprintf(stderr, "instance %d, step %d: set %d, step %d, get %d\n", i, k, set, step, get);
        pthread_mutex_unlock(&lock);
    }
}

static int leaves(int w, int k) { return churn > 0 && k % churn == churn - 1 && (k / churn) % n_workers == w; }

static void *worker(void *arg) {
    int w = (int)(long)arg, seen = first_seen[w]; /* the step done before this thread started */
    for (;;) {
        pthread_mutex_lock(&lock);
        while (current == seen) pthread_cond_wait(&wake, &lock);
        int k = current;
        pthread_mutex_unlock(&lock);
        if (k >= steps) return NULL;
        for (int i = 0; i < n_inst; i++)
            if ((i + k) % n_workers == w) advance(i, k);
        seen = k;
        pthread_mutex_lock(&lock);
        done_count++;
        pthread_cond_signal(&finished);
        pthread_mutex_unlock(&lock);
        if (leaves(w, k)) return NULL; /* the thread exits while the others go on calling */
    }
}

static void read_plan(const char *file, int *n_out_total, int out_index[][2], int *n_outputs) {
    FILE *f = fopen(file, "r");
    if (!f) { perror(file); exit(2); }
    char kind[16], a[4096], b[256], c[256];
    int slot = 0;
    while (fscanf(f, "%15s", kind) == 1) {
        if (!strcmp(kind, "fmu")) {
            if (fscanf(f, "%4095s %255s %255s", a, b, c) != 3 || n_inst == MAX) exit(2);
            char path[8192], uri[8192];
            snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", a, b);
            snprintf(uri, sizeof uri, "file://%s/resources", a);
            void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
            if (!lib) { fprintf(stderr, "%s\n", dlerror()); exit(2); }
            Instance *m = &inst[n_inst];
            m->instantiate = (Instantiate)fmi2_symbol(lib, "fmi2Instantiate");
            m->setup = (Setup)fmi2_symbol(lib, "fmi2SetupExperiment");
            m->enter = (Call)fmi2_symbol(lib, "fmi2EnterInitializationMode");
            m->exit_init = (Call)fmi2_symbol(lib, "fmi2ExitInitializationMode");
            m->terminate = (Call)fmi2_symbol(lib, "fmi2Terminate");
            m->step = (DoStep)fmi2_symbol(lib, "fmi2DoStep");
            m->set_real = (SetReal)fmi2_symbol(lib, "fmi2SetReal");
            m->get_real = (GetReal)fmi2_symbol(lib, "fmi2GetReal");
            m->set_boolean = (SetBoolean)fmi2_symbol(lib, "fmi2SetBoolean");
            m->free_instance = (Free)fmi2_symbol(lib, "fmi2FreeInstance");
            static Callbacks callbacks = {fmi2_logger, calloc, free, NULL, NULL};
            char name[32];
            snprintf(name, sizeof name, "instance%d", n_inst);
            m->c = m->instantiate(name, 1, c, uri, &callbacks, 0, 1);
            if (!m->c) { fprintf(stderr, "instantiation of %s failed\n", b); exit(3); }
            n_inst++;
        } else if (!strcmp(kind, "real") || !strcmp(kind, "bool")) {
            int i; unsigned vr; double value;
            if (fscanf(f, "%d %u %lf", &i, &vr, &value) != 3 || i >= n_inst) exit(2);
            int flag = value != 0.0;
            if (kind[0] == 'r' ? inst[i].set_real(inst[i].c, &vr, 1, &value) > 1
                               : inst[i].set_boolean(inst[i].c, &vr, 1, &flag) > 1) exit(4);
        } else if (!strcmp(kind, "connect")) {
            int from, to; unsigned out_vr, in_vr;
            if (fscanf(f, "%d %u %d %u", &from, &out_vr, &to, &in_vr) != 4 || from >= n_inst || to >= n_inst) exit(2);
            Instance *src = &inst[from], *dst = &inst[to];
            int j = 0;
            while (j < src->n_out && src->out_vr[j] != out_vr) j++;
            if (j == src->n_out) {
                if (src->n_out == MAX) exit(2);
                src->out_vr[src->n_out++] = out_vr;
            }
            if (dst->n_in == MAX) exit(2);
            dst->in_vr[dst->n_in] = in_vr;
            dst->in_from[dst->n_in++] = -1 - (from * MAX + j); /* resolved below */
        } else if (!strcmp(kind, "output")) {
            if (fscanf(f, "%d %u", &out_index[*n_outputs][0], (unsigned *)&out_index[*n_outputs][1]) != 2) exit(2);
            (*n_outputs)++;
        } else {
            fprintf(stderr, "unknown plan line %s\n", kind);
            exit(2);
        }
    }
    fclose(f);
    for (int i = 0; i < n_inst; i++) {
        inst[i].out_base = slot;
        slot += inst[i].n_out;
    }
    for (int i = 0; i < n_inst; i++)
        for (int j = 0; j < inst[i].n_in; j++) {
            int code = -1 - inst[i].in_from[j];
            inst[i].in_from[j] = inst[code / MAX].out_base + code % MAX;
        }
    *n_out_total = slot;
}

int main(int argc, char **argv) {
    if (argc != 5 && argc != 6) {
        fprintf(stderr, "usage: %s plan threads steps step [churn]\n", argv[0]);
        return 2;
    }
    n_workers = atoi(argv[2]);
    steps = atoi(argv[3]);
    h = atof(argv[4]);
    churn = argc == 6 ? atoi(argv[5]) : 0;
    if (n_workers > MAX) return 2;
    int outputs[MAX][2], n_outputs = 0, n_slots = 0;
    read_plan(argv[1], &n_slots, outputs, &n_outputs);
    for (int i = 0; i < n_inst; i++) {
        Instance *m = &inst[i];
        if (m->setup(m->c, 0, 0.0, 0.0, 0, 0.0) > 1 || m->enter(m->c) > 1 || m->exit_init(m->c) > 1) {
            fprintf(stderr, "initialization failed\n");
            return 4;
        }
    }
    for (int i = 0; i < n_inst; i++) /* the outputs after initialization feed the first step */
        if (inst[i].n_out && inst[i].get_real(inst[i].c, inst[i].out_vr, inst[i].n_out, &slots[1][inst[i].out_base]) > 1)
            return 4;
    pthread_t threads[MAX], left[MAX];
    int started = 0, n_left = 0;
    for (int w = 0; w < n_workers; w++, started++) first_seen[w] = -1, pthread_create(&threads[w], NULL, worker, (void *)(long)w);
    for (int k = 0; k < steps; k++) {
        if (n_workers == 0) {
            for (int i = 0; i < n_inst; i++) advance(i, k);
            continue;
        }
        pthread_mutex_lock(&lock);
        done_count = 0;
        current = k;
        pthread_cond_broadcast(&wake);
        while (done_count < n_workers) pthread_cond_wait(&finished, &lock);
        pthread_mutex_unlock(&lock);
        for (int j = 0; j < n_left; j++) pthread_join(left[j], NULL); /* those that left a step ago */
        n_left = 0;
        for (int w = 0; w < n_workers; w++)
            if (leaves(w, k)) { /* it may still be exiting during the next step: joined after it */
                left[n_left++] = threads[w];
                first_seen[w] = k;
                pthread_create(&threads[w], NULL, worker, (void *)(long)w);
                started++;
            }
    }
    for (int j = 0; j < n_left; j++) pthread_join(left[j], NULL);
    pthread_mutex_lock(&lock);
    current = steps;
    pthread_cond_broadcast(&wake);
    pthread_mutex_unlock(&lock);
    for (int w = 0; w < n_workers; w++) pthread_join(threads[w], NULL);
    if (failures) { fprintf(stderr, "%d calls failed\n", failures); return 5; }
    for (int o = 0; o < n_outputs; o++) {
        double value;
        unsigned vr = (unsigned)outputs[o][1];
        inst[outputs[o][0]].get_real(inst[outputs[o][0]].c, &vr, 1, &value);
        printf("output %d %u %.17g\n", outputs[o][0], vr, value);
    }
    for (int i = 0; i < n_inst; i++) {
        inst[i].terminate(inst[i].c);
        inst[i].free_instance(inst[i].c);
    }
    printf("threads started %d\n", started);
    /* Python thread states left (every worker has been joined): libpython is in the process. */
    void *(*main_interpreter)(void) = (void *(*)(void))dlsym(RTLD_DEFAULT, "PyInterpreterState_Main");
    void *(*head)(void *) = (void *(*)(void *))dlsym(RTLD_DEFAULT, "PyInterpreterState_ThreadHead");
    void *(*next)(void *) = (void *(*)(void *))dlsym(RTLD_DEFAULT, "PyThreadState_Next");
    if (main_interpreter && head && next) {
        int n = 0;
        for (void *t = head(main_interpreter()); t; t = next(t)) n++;
        printf("python thread states %d\n", n);
    }
    fflush(stdout);
    return 0;
}
