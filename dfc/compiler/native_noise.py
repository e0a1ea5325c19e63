"""The philox noise of the next step, drawn on a second core while this step runs (docs/semantics.md, "Noise").

Each call site of the kernels that adds one stream's fresh noise (``dst += scale * xi``, dfc/semantics/philox.py)
owns a slot: a buffer of its n numbers and the counter (key, step) they were drawn for. After the kernel has
added step t's numbers it asks a worker thread for step t + 1's; when the kernel reaches the call site again it
adds the buffer if the worker has filled it for exactly the counter the stream now holds, and draws in place
otherwise (the worker behind, the counter reset or loaded from a checkpoint, another stream on the same site).
The numbers are a pure function of key and counter, so both ways give the same bits:

    worker:  buf = -0 + xi * 1 = xi      (dfc_noise_f on a buffer of -0: exact for every xi, -0 included)
    kernel:  dst = dst + (T) buf * scale  (the operations dfc_noise_f and dfc_noise_d do on xi)

A slot's state moves IDLE -> OWNED (the kernel) -> REQUESTED -> FILLING (the worker) -> READY -> OWNED ...;
a REQUESTED slot the worker has not started is taken back by the kernel, and a slot the worker is filling is
left to it (the kernel draws in place: it never waits). The worker sleeps on a condition
variable when it has nothing to do (it never spins, so it burns no CPU a step's own work could use) and is woken
for a batch of requests (a quarter of the call sites, or the step's last site): a few wake-ups a step. It is
started by ``dfc_prefetch(1)`` (``prefetch`` below decides: ``$DFC_NOISE_THREAD`` = 1, 0 or auto, auto
meaning "this process may use two cores, and one is free"); a forked child starts without it and restarts it when asked.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from typing import Iterator

ENV = "DFC_NOISE_THREAD"


def prefetch() -> bool:
    """Whether to draw the next step's philox noise on a worker thread: ``$DFC_NOISE_THREAD`` 1 or 0, else (auto)
    when this process may run on two cores or more and the last minute's load average leaves one of them free
    (on busy cores the thread only competes with the step; a sweep with a worker per core sets 0 for its workers)."""
    wanted = os.environ.get(ENV, "auto").strip().lower()
    if wanted in ("1", "on", "true"):
        return True
    if wanted in ("0", "off", "false"):
        return False
    if wanted != "auto":
        raise ValueError(f"${ENV}={wanted!r}: use 1 (a noise thread), 0 (none) or auto (one when a core is free)")
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return cores >= 2 and os.getloadavg()[0] < cores - 0.5


@contextmanager
def drawn_in_place(override_user: bool = False) -> Iterator[None]:
    """Within the block the philox noise is drawn in place (``$DFC_NOISE_THREAD=0``, inherited by child processes);
    a value the user set is kept unless ``override_user``, and is back afterwards either way."""
    before = os.environ.get(ENV)
    if before is not None and not override_user:
        yield
        return
    os.environ[ENV] = "0"
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = before


def c_source(sizes: list[int]) -> str:
    """The slots of the call sites (``sizes``: each one's n, in the order the renderer numbers them), the worker,
    ``dfc_pnoise_f`` / ``dfc_pnoise_d`` (the kernels' calls) and the exported ``dfc_prefetch`` and
    ``dfc_prefetch_counts``. Needs ``dfc_noise_f`` and ``dfc_noise_d`` (philox.c_source) before it."""
    buffers = "\n".join(f"static float dfc_pb{s}[{max(n, 1)}] __attribute__((aligned(64)));" for s, n in enumerate(sizes))
    slots = ", ".join(f"{{0, {{0, 0, 0, 0}}, {n}, dfc_pb{s}}}" for s, n in enumerate(sizes))
    return f"""\
#include <pthread.h>
/* the next step's philox noise on a worker thread: dfc/compiler/native_noise.py */
enum {{ DFC_IDLE, DFC_OWNED, DFC_REQUESTED, DFC_FILLING, DFC_READY }};
typedef struct {{ int state; uint32_t tag[4]; long n; float *buf; }} dfc_slot;
#define DFC_NSLOTS {len(sizes)}
{buffers}
static dfc_slot dfc_slots[DFC_NSLOTS] = {{{slots}}};
#define DFC_BATCH {max(1, len(sizes) // 4)}
static int dfc_on = 0, dfc_up = 0, dfc_sleeping = 0, dfc_forks = 0, dfc_waiting = 0;
static long dfc_counts[2];  /* numbers added from a buffer, drawn in place */
static pthread_mutex_t dfc_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t dfc_cv = PTHREAD_COND_INITIALIZER;
#define DFC_LOAD(p) __atomic_load_n(p, __ATOMIC_SEQ_CST)
#define DFC_STORE(p, v) __atomic_store_n(p, v, __ATOMIC_SEQ_CST)
static inline int dfc_cas(int *p, int from, int to) {{
    return __atomic_compare_exchange_n(p, &from, to, 0, __ATOMIC_SEQ_CST, __ATOMIC_SEQ_CST);
}}
static int dfc_requested(int from) {{
    for (int k = 0; k < DFC_NSLOTS; k++) {{
        int s = (from + k) % DFC_NSLOTS;
        if (DFC_LOAD(&dfc_slots[s].state) == DFC_REQUESTED) return s;
    }}
    return -1;
}}
static void *dfc_worker(void *unused) {{
    (void)unused;
    int cursor = 0;
    for (;;) {{
        int s = dfc_requested(cursor);
        if (s < 0) {{  /* nothing to do: sleep until a kernel has asked for a batch (no spinning: no CPU burnt) */
            pthread_mutex_lock(&dfc_mu);
            DFC_STORE(&dfc_sleeping, 1);
            while ((s = dfc_requested(cursor)) < 0) pthread_cond_wait(&dfc_cv, &dfc_mu);
            DFC_STORE(&dfc_sleeping, 0);
            pthread_mutex_unlock(&dfc_mu);
        }}
        dfc_slot *p = &dfc_slots[s];
        if (dfc_cas(&p->state, DFC_REQUESTED, DFC_FILLING)) {{
            uint32_t c[4]; memcpy(c, p->tag, sizeof c);
            for (long i = 0; i < p->n; i++) p->buf[i] = -0.0f;
            dfc_noise_f(c, p->buf, p->n, 1.0f);
            DFC_STORE(&p->state, DFC_READY);
        }}
        cursor = (s + 1) % DFC_NSLOTS;
    }}
    return 0;
}}
static void dfc_after_fork(void) {{  /* the child has no worker: every slot it was using is free again */
    dfc_up = 0; dfc_sleeping = 0;
    pthread_mutex_init(&dfc_mu, 0); pthread_cond_init(&dfc_cv, 0);
    for (int s = 0; s < DFC_NSLOTS; s++) if (dfc_slots[s].state != DFC_READY) dfc_slots[s].state = DFC_IDLE;
}}
/* 1: request the next step's numbers from a worker (started now if need be); 0: draw in place. Returns the setting */
int dfc_prefetch(int on) {{
    if (on && !DFC_LOAD(&dfc_up)) {{
        if (!dfc_forks) {{ pthread_atfork(0, 0, dfc_after_fork); dfc_forks = 1; }}
        pthread_attr_t attr; pthread_t thread;
        pthread_attr_init(&attr); pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
        if (pthread_create(&thread, &attr, dfc_worker, 0) != 0) on = 0; else DFC_STORE(&dfc_up, 1);
        pthread_attr_destroy(&attr);
    }}
    DFC_STORE(&dfc_on, on);
    return on;
}}
void dfc_prefetch_counts(long *out) {{ out[0] = DFC_LOAD(&dfc_counts[0]); out[1] = DFC_LOAD(&dfc_counts[1]); }}
/* the slot of call site s, taken by this kernel; -1 if the worker is filling it (the kernel never waits: under
   load the worker may be off its core) or another thread's kernel has it */
static int dfc_take(int s) {{
    dfc_slot *p = &dfc_slots[s];
    for (;;) {{
        int st = DFC_LOAD(&p->state);
        if (st == DFC_OWNED || st == DFC_FILLING) return -1;
        if (dfc_cas(&p->state, st, DFC_OWNED)) return st;
    }}
}}
static void dfc_give(int s, const uint32_t *c) {{  /* ask for the numbers of the stream's next step */
    dfc_slot *p = &dfc_slots[s];
    if (!DFC_LOAD(&dfc_on)) {{ DFC_STORE(&p->state, DFC_IDLE); return; }}
    memcpy(p->tag, c, sizeof p->tag);
    DFC_STORE(&p->state, DFC_REQUESTED);
    /* a sleeping worker is woken for a batch (a quarter of the sites) or by the step's last site: a few wake-ups
       a step, not one a site */
    int waiting = __atomic_add_fetch(&dfc_waiting, 1, __ATOMIC_SEQ_CST);
    if ((waiting >= DFC_BATCH || s == DFC_NSLOTS - 1) && DFC_LOAD(&dfc_sleeping)) {{
        DFC_STORE(&dfc_waiting, 0);
        pthread_mutex_lock(&dfc_mu); pthread_cond_signal(&dfc_cv); pthread_mutex_unlock(&dfc_mu);
    }}
}}
#define DFC_PNOISE(NAME, DRAW, T) \\
static void NAME(int s, uint32_t *restrict c, T *restrict dst, long n, T scale) {{ \\
    int st = dfc_take(s); \\
    if (st < 0) {{ DRAW(c, dst, n, scale); __atomic_fetch_add(&dfc_counts[1], n, __ATOMIC_RELAXED); return; }} \\
    const dfc_slot *p = &dfc_slots[s]; \\
    if (st == DFC_READY && p->n == n && memcmp(p->tag, c, sizeof p->tag) == 0) {{ \\
        const float *restrict b = p->buf; \\
        for (long i = 0; i < n; i++) dst[i] = dst[i] + (T)b[i] * scale; \\
        c[2] += 1u; c[3] += c[2] == 0u; \\
        __atomic_fetch_add(&dfc_counts[0], n, __ATOMIC_RELAXED); \\
    }} else {{ \\
        DRAW(c, dst, n, scale); \\
        __atomic_fetch_add(&dfc_counts[1], n, __ATOMIC_RELAXED); \\
    }} \\
    dfc_give(s, c); \\
}}
DFC_PNOISE(dfc_pnoise_f, dfc_noise_f, float)
DFC_PNOISE(dfc_pnoise_d, dfc_noise_d, double)
"""
