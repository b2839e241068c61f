/* cp2112sim: emulate just enough of a Silicon Labs CP2112 (USB HID to
 * SMBus/GPIO bridge) through /dev/uhid so that the real hid-cp2112 driver
 * binds and registers an 8-line gpiochip. Input pin levels are set by
 * writing lines "PIN VALUE" (e.g. "0 1") to the control FIFO/file argv[1].
 * usage: cp2112sim CONTROL_FIFO */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <linux/uhid.h>

static const uint8_t rdesc[] = {
  0x06, 0x00, 0xff, 0x09, 0x01, 0xa1, 0x01,            /* vendor page, application */
#define FEAT(id, n) 0x85, id, 0x09, 0x01, 0x15, 0x00, 0x26, 0xff, 0x00, 0x75, 0x08, 0x95, n, 0xb1, 0x02
  FEAT(0x02, 4), FEAT(0x03, 1), FEAT(0x04, 2), FEAT(0x05, 2), FEAT(0x06, 13), FEAT(0x20, 1),
  0x85, 0x13, 0x09, 0x01, 0x15, 0x00, 0x26, 0xff, 0x00, 0x75, 0x08, 0x95, 63, 0x81, 0x02, /* input */
  0x85, 0x10, 0x09, 0x01, 0x15, 0x00, 0x26, 0xff, 0x00, 0x75, 0x08, 0x95, 63, 0x91, 0x02, /* output */
  0xc0 };

static int ufd;
static uint8_t dir = 0, pins = 0, outv = 0, pushpull = 0xff;

static void send_ev(struct uhid_event *e) {
  if (write(ufd, e, sizeof *e) != sizeof *e) { perror("uhid write"); exit(2); }
}

int main(int argc, char **argv) {
  if (argc < 2) { fprintf(stderr, "usage: %s CONTROL_FIFO\n", argv[0]); return 2; }
  ufd = open("/dev/uhid", O_RDWR | O_CLOEXEC);
  if (ufd < 0) { perror("/dev/uhid"); return 2; }
  int cfd = open(argv[1], O_RDWR | O_NONBLOCK); /* RDWR so the FIFO never hits EOF */
  if (cfd < 0) { perror(argv[1]); return 2; }
  struct uhid_event e;
  memset(&e, 0, sizeof e);
  e.type = UHID_CREATE2;
  strcpy((char *)e.u.create2.name, "Silicon Labs CP2112 (simulated)");
  strcpy((char *)e.u.create2.phys, "cp2112sim");
  e.u.create2.rd_size = sizeof rdesc;
  memcpy(e.u.create2.rd_data, rdesc, sizeof rdesc);
  e.u.create2.bus = 0x03; /* BUS_USB: hid-cp2112 matches HID_USB_DEVICE(0x10c4, 0xea90) */
  e.u.create2.vendor = 0x10c4;
  e.u.create2.product = 0xea90;
  e.u.create2.version = 0x0100;
  send_ev(&e);
  fprintf(stderr, "cp2112sim: created\n");
  char cbuf[256]; size_t cl = 0;
  for (;;) {
    struct pollfd p[2] = { { ufd, POLLIN }, { cfd, POLLIN } };
    if (poll(p, 2, -1) < 0) { if (errno == EINTR) continue; perror("poll"); return 2; }
    if (p[1].revents & POLLIN) {
      ssize_t n = read(cfd, cbuf + cl, sizeof cbuf - 1 - cl);
      if (n > 0) {
        cl += n; cbuf[cl] = 0;
        char *nl;
        while ((nl = strchr(cbuf, '\n'))) {
          *nl = 0; int pin, val;
          if (sscanf(cbuf, "%d %d", &pin, &val) == 2 && pin >= 0 && pin < 8) {
            pins = val ? pins | (1 << pin) : pins & ~(1 << pin);
            fprintf(stderr, "cp2112sim: pin %d := %d\n", pin, val);
          }
          memmove(cbuf, nl + 1, cl - (nl + 1 - cbuf)); cl -= nl + 1 - cbuf; cbuf[cl] = 0;
        }
      }
    }
    if (!(p[0].revents & POLLIN)) continue;
    memset(&e, 0, sizeof e);
    if (read(ufd, &e, sizeof e) <= 0) { perror("uhid read"); return 2; }
    struct uhid_event r;
    memset(&r, 0, sizeof r);
    switch (e.type) {
    case UHID_GET_REPORT: {
      uint8_t *d = r.u.get_report_reply.data;
      r.type = UHID_GET_REPORT_REPLY;
      r.u.get_report_reply.id = e.u.get_report.id;
      d[0] = e.u.get_report.rnum;
      switch (e.u.get_report.rnum) {
      case 0x02: d[1] = dir; d[2] = pushpull; d[3] = 0; d[4] = 0; r.u.get_report_reply.size = 5; break;
      case 0x03: d[1] = (pins & ~dir) | (outv & dir); r.u.get_report_reply.size = 2; break;
      case 0x05: d[1] = 0x0c; d[2] = 0x02; r.u.get_report_reply.size = 3; break;
      case 0x06: d[1] = 0; d[2] = 1; d[3] = 0x86; d[4] = 0xa0; /* 100 kHz */ r.u.get_report_reply.size = 14; break;
      case 0x20: d[1] = 0xff; r.u.get_report_reply.size = 2; break;
      default: r.u.get_report_reply.size = 64; break; /* strings etc.: zeros */
      }
      send_ev(&r);
      break;
    }
    case UHID_SET_REPORT: {
      const uint8_t *d = e.u.set_report.data;
      if (e.u.set_report.rnum == 0x02 && e.u.set_report.size >= 3) { dir = d[1]; pushpull = d[2]; }
      if (e.u.set_report.rnum == 0x04 && e.u.set_report.size >= 3) outv = (outv & ~d[2]) | (d[1] & d[2]);
      r.type = UHID_SET_REPORT_REPLY;
      r.u.set_report_reply.id = e.u.set_report.id;
      send_ev(&r);
      break;
    }
    case UHID_START: fprintf(stderr, "cp2112sim: START\n"); break;
    case UHID_OPEN: fprintf(stderr, "cp2112sim: OPEN\n"); break;
    default: break; /* OUTPUT (SMBus requests), CLOSE, STOP: ignored */
    }
  }
}
