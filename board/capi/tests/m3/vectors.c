/* The Cortex-M3's vector table for the C caller under QEMU: the initial stack pointer at the
   top of RAM and the reset vector at newlib's _start (rdimon: semihosting for printf and
   exit). Every other exception stops in a loop. */
extern void _start(void);
extern char __stack[];

static void stop(void) {
    for (;;) {
    }
}

__attribute__((section(".vectors"), used)) static void *const vectors[16] = {
    __stack, (void *)_start, (void *)stop, (void *)stop, (void *)stop, (void *)stop,
    (void *)stop, 0, 0, 0, 0, (void *)stop, (void *)stop, 0, (void *)stop, (void *)stop,
};
