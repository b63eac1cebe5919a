/* A plain Cyclone DDS C program whose types dockline is not compiled with.
 *
 *   foreign_talker KIND TOPIC      KIND: reading | status | config | opaque
 *
 * Joins domain $ROS_DOMAIN_ID (CYCLONEDDS_URI as the caller set it), waits for a reader,
 * publishes the three samples of its kind (reliable, so none is lost) and stays until
 * killed or 60 s have passed. "opaque" publishes Readings under a descriptor stripped of
 * its type information, as a DDS without XTypes type discovery would. The sample values
 * are the ones tests/integration/test_type_echo.cpp expects. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "foreign_types.h"

static volatile sig_atomic_t stop = 0;
static void on_signal(int sig) { (void)sig; stop = 1; }

static void reading(foreign_Reading* r, int i, int32_t* counts, foreign_Point* path) {
  static char* labels[] = {"first", "second one", "it's: third"};
  static const double values[] = {0.5, 3.25, 1e-3};
  memset(r, 0, sizeof *r);
  r->id = 100 + i;
  r->label = labels[i];
  r->where.x = 1.5 + i;
  r->where.y = -2.25;
  for (int k = 0; k < i; ++k) counts[k] = 10 * i + k;
  r->counts._length = r->counts._maximum = (uint32_t)i;
  r->counts._buffer = i ? counts : NULL;
  for (int k = 0; k < 3; ++k) r->grid[k] = (int16_t)(-(10 * i + k + 1));
  r->color = (foreign_Color)i;
  r->flag = (uint8_t)(0xF0 + i);
  r->value = values[i];
  static int32_t aliased[] = {-7, 7};
  r->aliased._length = r->aliased._maximum = 2;
  r->aliased._buffer = aliased;
  for (int k = 0; k <= i; ++k) {
    path[k].x = k;
    path[k].y = -k;
  }
  r->path._length = r->path._maximum = (uint32_t)(i + 1);
  r->path._buffer = path;
}

static void status(foreign_Status* s, int i, int32_t* extra) {
  static char* tags[] = {"alpha", "beta", "gamma"};
  memset(s, 0, sizeof *s);
  s->stamp = 1700000000000000000ull + (uint64_t)i;
  snprintf(s->name, sizeof s->name, "status-%d", i);
  s->mode = foreign_BLUE;
  s->tags._length = s->tags._maximum = (uint32_t)i;
  s->tags._buffer = i ? tags : NULL;
  s->level = 0.75f * (float)(i + 1);
  *extra = 42;
  s->extra = (i % 2) ? extra : NULL;
  if (i == 0) { s->choice._d = 1; s->choice._u.number = 5; }
  else if (i == 1) { s->choice._d = 2; s->choice._u.text = "hello"; }
  else { s->choice._d = 9; s->choice._u.other = 2.5; }
}

static void config(foreign_Config* c, int i) {
  static double limits[] = {-1.0, 1.0};
  memset(c, 0, sizeof *c);
  c->gain = 3 + i;
  c->mode = "auto";
  c->limits._length = c->limits._maximum = 2;
  c->limits._buffer = limits;
  c->origin.x = 0.25 * i;
  c->origin.y = 1.0;
  c->flags = i == 0 ? (foreign_READ | foreign_EXEC) : i == 1 ? foreign_WRITE : 0;
  c->small = (uint8_t)(250 + i);
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: foreign_talker reading|status|config|opaque TOPIC\n");
    return 2;
  }
  const char* kind = argv[1];
  const char* env = getenv("ROS_DOMAIN_ID");
  dds_domainid_t domain = env ? (dds_domainid_t)atoi(env) : 0;
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);

  const dds_topic_descriptor_t* r = &foreign_Reading_desc;
  /* The descriptor's members are const: build the stripped copy in its initializer. */
  dds_topic_descriptor_t opaque = {.m_size = r->m_size, .m_align = r->m_align,
                                   .m_flagset = r->m_flagset & ~(uint32_t)DDS_TOPIC_XTYPES_METADATA,
                                   .m_nkeys = r->m_nkeys, .m_typename = "foreign::Opaque", .m_keys = r->m_keys,
                                   .m_nops = r->m_nops, .m_ops = r->m_ops, .m_meta = r->m_meta};
  const dds_topic_descriptor_t* desc;
  if (!strcmp(kind, "reading")) desc = &foreign_Reading_desc;
  else if (!strcmp(kind, "status")) desc = &foreign_Status_desc;
  else if (!strcmp(kind, "config")) desc = &foreign_Config_desc;
  else if (!strcmp(kind, "opaque")) {
    desc = &opaque;
  } else {
    fprintf(stderr, "foreign_talker: unknown kind '%s'\n", kind);
    return 2;
  }

  dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "foreign_talker: participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t tp = dds_create_topic(pp, desc, argv[2], NULL, NULL);
  if (tp < 0) {
    fprintf(stderr, "foreign_talker: topic: %s\n", dds_strretcode(tp));
    return 1;
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  dds_entity_t wr = dds_create_writer(pp, tp, qos, NULL);
  dds_delete_qos(qos);
  if (wr < 0) {
    fprintf(stderr, "foreign_talker: writer: %s\n", dds_strretcode(wr));
    return 1;
  }
  printf("foreign_talker: %s on %s, waiting for a reader\n", desc->m_typename, argv[2]);
  fflush(stdout);

  /* Publish only once a reader is matched: the samples are volatile. */
  dds_set_status_mask(wr, DDS_PUBLICATION_MATCHED_STATUS);
  dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, wr, 0);
  dds_time_t end = dds_time() + DDS_SECS(60);
  dds_publication_matched_status_t st = {0};
  while (!stop && dds_time() < end) {
    dds_get_publication_matched_status(wr, &st);
    if (st.current_count > 0) break;
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(200));
  }
  if (st.current_count == 0) {
    fprintf(stderr, "foreign_talker: no reader matched\n");
    return 1;
  }
  for (int i = 0; i < 3; ++i) {
    dds_return_t rc;
    int32_t counts[3], extra;
    foreign_Point path[3];
    union { foreign_Reading r; foreign_Status s; foreign_Config c; } u;
    if (!strcmp(kind, "status")) { status(&u.s, i, &extra); rc = dds_write(wr, &u.s); }
    else if (!strcmp(kind, "config")) { config(&u.c, i); rc = dds_write(wr, &u.c); }
    else { reading(&u.r, i, counts, path); rc = dds_write(wr, &u.r); }
    if (rc != DDS_RETCODE_OK) {
      fprintf(stderr, "foreign_talker: write: %s\n", dds_strretcode(rc));
      return 1;
    }
  }
  dds_wait_for_acks(wr, DDS_SECS(10));
  printf("foreign_talker: published 3\n");
  fflush(stdout);
  while (!stop && dds_time() < end) dds_sleepfor(DDS_MSECS(100));
  dds_delete(pp);
  return 0;
}
