/* vidfeed: plays a Y4M recording into vivid's video output so that vivid's output-to-capture
 * loopback shows it on the capture node, one recorded frame per captured frame, for the
 * kernel-in-the-loop tier (tests/kernel/init.sh).
 *
 * usage: vidfeed CAPDEV OUTDEV FILE.y4m
 *
 * Sets up vivid (6.1): the fastest 640x480 DV timing on both nodes, 'Loop Video' = 1 and
 * 'OSD Text Mode' = 2 (none) on the capture node, and the output format to the recording's size
 * in GREY; the capture side (easecamd) asks for the same size and format, and vivid's scaler
 * takes it up to 640x480 and back down, byte-exact (nearest neighbour).
 * Then it shows frame 0 and prints "FEED READY". On SIGUSR1 it plays frames 1.. in lockstep with
 * whoever captures: vivid's capture copies whatever output buffer is at the head of the output
 * queue, and vivid's output releases the head only when another buffer waits behind it (6.1
 * vivid-kthread-out.c), so a frame stays on the "wire" until the next one is queued. Frame k is
 * queued once a capture buffer was filled after frame k-1 reached the head: a slow consumer
 * (easecamd under emulation) gets every recorded frame once, in order; a fast one gets some
 * twice: a frame is shown twice when the next one reaches the head only after the next capture
 * tick, so vidfeed reacts at real-time priority (SCHED_FIFO), polling every millisecond, and is
 * not starved by the device under test on the guest's two vCPUs. Capture fills are seen through VIDIOC_QUERYBUF on the capture node, which the V4L2
 * core answers for any open file ("anyone can query buffers"), without touching easecamd's
 * queue. After the last frame it prints "FEED DONE <frames>" and holds that frame until SIGTERM.
 * Only 8-bit Y4M (mono, or the luma of 4:2:0/4:4:4) is read. */
#include <errno.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>
#include <linux/videodev2.h>

#define NOUT 4
#define STALL_S 120 /* no capture for this long: the consumer is gone */

static volatile sig_atomic_t go, quit;
static double loop_hz;
static void on_usr1(int s) { (void)s; go = 1; }
static void on_term(int s) { (void)s; quit = 1; }

static void die(const char *what) { fprintf(stderr, "vidfeed: %s: %s\n", what, strerror(errno)); exit(2); }
static int xioctl(int fd, unsigned long r, void *a) {
  int e;
  do e = ioctl(fd, r, a); while (e < 0 && errno == EINTR);
  return e;
}
static double now_s(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + t.tv_nsec / 1e9; }
static void nap_ms(int ms) { struct timespec t = { 0, ms * 1000000L }; nanosleep(&t, 0); }

/* The recording: every frame's luma, back to back. */
static uint8_t *frames;
static unsigned width, height, nframes;

static void load_y4m(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) die(path);
  char line[512];
  if (!fgets(line, sizeof line, f) || strncmp(line, "YUV4MPEG2 ", 10)) { fprintf(stderr, "vidfeed: %s: not a Y4M file\n", path); exit(2); }
  char chroma[32] = "420jpeg";
  for (char *tok = strtok(line + 10, " \n"); tok; tok = strtok(0, " \n")) {
    if (tok[0] == 'W') width = atoi(tok + 1);
    else if (tok[0] == 'H') height = atoi(tok + 1);
    else if (tok[0] == 'C') snprintf(chroma, sizeof chroma, "%s", tok + 1);
  }
  size_t luma = (size_t)width * height, extra;
  if (!strncmp(chroma, "mono", 4)) extra = 0;
  else if (!strncmp(chroma, "420", 3)) extra = 2 * (((size_t)width + 1) / 2) * ((height + 1) / 2);
  else if (!strcmp(chroma, "444")) extra = 2 * luma;
  else { fprintf(stderr, "vidfeed: %s: chroma %s not supported\n", path, chroma); exit(2); }
  if (!width || !height) { fprintf(stderr, "vidfeed: %s: no size\n", path); exit(2); }
  size_t cap = 0;
  for (;;) {
    if (!fgets(line, sizeof line, f)) break;
    if (strncmp(line, "FRAME", 5)) { fprintf(stderr, "vidfeed: %s: frame %u: no FRAME marker\n", path, nframes); exit(2); }
    if (nframes == cap) {
      cap = cap ? 2 * cap : 64;
      frames = realloc(frames, cap * luma);
      if (!frames) die("realloc");
    }
    if (fread(frames + nframes * luma, 1, luma, f) != luma || fseek(f, (long)extra, SEEK_CUR) != 0) {
      fprintf(stderr, "vidfeed: %s: frame %u is short\n", path, nframes); exit(2);
    }
    nframes++;
  }
  fclose(f);
  if (!nframes) { fprintf(stderr, "vidfeed: %s: no frames\n", path); exit(2); }
}

static void set_ctrl(int fd, const char *name, int value) {
  struct v4l2_queryctrl qc = { .id = V4L2_CTRL_FLAG_NEXT_CTRL };
  while (xioctl(fd, VIDIOC_QUERYCTRL, &qc) == 0) {
    if (!strcmp((char *)qc.name, name)) {
      struct v4l2_control c = { .id = qc.id, .value = value };
      if (xioctl(fd, VIDIOC_S_CTRL, &c) < 0) die(name);
      return;
    }
    qc.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  fprintf(stderr, "vidfeed: control '%s' not found (a vivid newer than 6.1 connects HDMI differently)\n", name);
  exit(2);
}

/* The 640x480 timing with the highest frame rate (DMT 640x480p85 in 6.1's list): the loop's
 * step is two ticks of it, so the shorter the tick, the slower a consumer may be and still get
 * every frame once. 640x480 is the smallest standard size, and vivid's scaler reaches 160x120
 * from it (a factor of 4 at most). */
static void set_fastest_640x480(int fd) {
  struct v4l2_dv_timings best = { 0 };
  double best_hz = 0;
  for (unsigned i = 0;; i++) {
    struct v4l2_enum_dv_timings et = { .index = i };
    if (xioctl(fd, VIDIOC_ENUM_DV_TIMINGS, &et) < 0) break;
    const struct v4l2_bt_timings *bt = &et.timings.bt;
    double frame = (double)V4L2_DV_BT_FRAME_WIDTH(bt) * V4L2_DV_BT_FRAME_HEIGHT(bt);
    double hz = frame > 0 ? bt->pixelclock / frame : 0;
    if (bt->width == 640 && bt->height == 480 && !bt->interlaced && hz > best_hz) { best = et.timings; best_hz = hz; }
  }
  if (best_hz == 0) { fprintf(stderr, "vidfeed: no 640x480 DV timing\n"); exit(2); }
  if (xioctl(fd, VIDIOC_S_DV_TIMINGS, &best) < 0) die("VIDIOC_S_DV_TIMINGS");
  loop_hz = best_hz;
}

/* How many capture buffers vivid has filled so far (from the newest filled buffer's sequence;
 * a buffer never filled has no timestamp). */
static long fills(int cap) {
  long best = 0;
  for (unsigned i = 0;; i++) {
    struct v4l2_buffer b = { .index = i, .type = V4L2_BUF_TYPE_VIDEO_CAPTURE, .memory = V4L2_MEMORY_MMAP };
    if (xioctl(cap, VIDIOC_QUERYBUF, &b) < 0) break;
    if ((b.timestamp.tv_sec || b.timestamp.tv_usec) && (long)b.sequence + 1 > best) best = (long)b.sequence + 1;
  }
  return best;
}

static int out_fd;
static void *out_mem[NOUT];
static size_t out_len[NOUT], out_image;
static int out_busy[NOUT];

static void queue_frame(unsigned k) {
  int i = 0;
  while (i < NOUT && out_busy[i]) i++;
  if (i == NOUT) { fprintf(stderr, "vidfeed: no free output buffer\n"); exit(2); }
  memcpy(out_mem[i], frames + (size_t)k * width * height, out_image);
  struct v4l2_buffer b = { .index = i, .type = V4L2_BUF_TYPE_VIDEO_OUTPUT, .memory = V4L2_MEMORY_MMAP,
                           .bytesused = out_image, .field = V4L2_FIELD_NONE };
  if (xioctl(out_fd, VIDIOC_QBUF, &b) < 0) die("VIDIOC_QBUF (output)");
  out_busy[i] = 1;
}

/* Waits until vivid's output released a buffer: the frame queued last is now at the head. */
static void wait_head_moved(void) {
  double t0 = now_s();
  for (;;) {
    struct v4l2_buffer b = { .type = V4L2_BUF_TYPE_VIDEO_OUTPUT, .memory = V4L2_MEMORY_MMAP };
    if (xioctl(out_fd, VIDIOC_DQBUF, &b) == 0) { out_busy[b.index] = 0; return; }
    if (errno != EAGAIN) die("VIDIOC_DQBUF (output)");
    if (quit) exit(0);
    if (now_s() - t0 > 10) { fprintf(stderr, "vidfeed: vivid's output stopped\n"); exit(1); }
    nap_ms(1);
  }
}

static void wait_fill_after(int cap, long seen) {
  double t0 = now_s();
  while (fills(cap) <= seen) {
    if (quit) exit(0);
    if (now_s() - t0 > STALL_S) { fprintf(stderr, "vidfeed: nothing captured for %d s\n", STALL_S); exit(1); }
    nap_ms(1);
  }
}

int main(int argc, char **argv) {
  if (argc != 4) { fprintf(stderr, "usage: vidfeed CAPDEV OUTDEV FILE.y4m\n"); return 2; }
  load_y4m(argv[3]);
  int cap = open(argv[1], O_RDWR | O_NONBLOCK);
  if (cap < 0) die(argv[1]);
  out_fd = open(argv[2], O_RDWR | O_NONBLOCK);
  if (out_fd < 0) die(argv[2]);
  set_fastest_640x480(cap);
  set_fastest_640x480(out_fd);
  set_ctrl(cap, "Loop Video", 1);
  set_ctrl(cap, "OSD Text Mode", 2);

  struct v4l2_format f = { .type = V4L2_BUF_TYPE_VIDEO_OUTPUT };
  f.fmt.pix.width = width;
  f.fmt.pix.height = height;
  f.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(out_fd, VIDIOC_S_FMT, &f) < 0) die("VIDIOC_S_FMT (output)");
  if (f.fmt.pix.width != width || f.fmt.pix.height != height || f.fmt.pix.pixelformat != V4L2_PIX_FMT_GREY ||
      f.fmt.pix.bytesperline != width) {
    fprintf(stderr, "vidfeed: output granted %ux%u bpl %u, not %ux%u GREY\n", f.fmt.pix.width, f.fmt.pix.height,
            f.fmt.pix.bytesperline, width, height);
    return 2;
  }
  out_image = (size_t)width * height;
  struct v4l2_requestbuffers rb = { .count = NOUT, .type = V4L2_BUF_TYPE_VIDEO_OUTPUT, .memory = V4L2_MEMORY_MMAP };
  if (xioctl(out_fd, VIDIOC_REQBUFS, &rb) < 0 || rb.count < NOUT) die("VIDIOC_REQBUFS (output)");
  for (int i = 0; i < NOUT; i++) {
    struct v4l2_buffer b = { .index = i, .type = V4L2_BUF_TYPE_VIDEO_OUTPUT, .memory = V4L2_MEMORY_MMAP };
    if (xioctl(out_fd, VIDIOC_QUERYBUF, &b) < 0) die("VIDIOC_QUERYBUF (output)");
    out_len[i] = b.length;
    out_mem[i] = mmap(0, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, out_fd, b.m.offset);
    if (out_mem[i] == MAP_FAILED) die("mmap");
  }

  struct sched_param sp = { .sched_priority = 10 };
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) fprintf(stderr, "vidfeed: no real-time priority (%s)\n", strerror(errno));
  signal(SIGUSR1, on_usr1);
  signal(SIGTERM, on_term);
  queue_frame(0);
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  if (xioctl(out_fd, VIDIOC_STREAMON, &type) < 0) die("VIDIOC_STREAMON (output)");
  printf("FEED READY %u frames of %ux%u, loop at %.2f Hz\n", nframes, width, height, loop_hz);
  fflush(stdout);

  while (!go && !quit) nap_ms(5);
  double t0 = now_s();
  for (unsigned k = 1; k < nframes && !quit; k++) {
    queue_frame(k);
    wait_head_moved();
    wait_fill_after(cap, fills(cap));
  }
  printf("FEED DONE %u frames in %.1f s\n", nframes, now_s() - t0);
  fflush(stdout);
  while (!quit) nap_ms(50);
  type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  xioctl(out_fd, VIDIOC_STREAMOFF, &type);
  return 0;
}
