/* Output transactions, file identity and temporary files (src/io/outfile.c,
 * include/pneudrive/output.h): what the CLI's all-or-nothing outputs rest on. */
#define _XOPEN_SOURCE 700

#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "pneudrive/output.h"
#include "test_util.h"

static char dir[64];

static int setup(void **state) {
  (void)state;
  strcpy(dir, "/tmp/pneu_test_outfile_XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  return system(cmd);
}

static void path_of(char *buf, size_t n, const char *name) { snprintf(buf, n, "%s/%s", dir, name); }

static void put(const char *name, const char *text) {
  char p[256];
  path_of(p, sizeof p, name);
  FILE *f = fopen(p, "w");
  assert_non_null(f);
  fputs(text, f);
  assert_int_equal(fclose(f), 0);
}

/* The file's text (up to 255 bytes), "" if absent. */
static const char *text_of(const char *name) {
  static char buf[256];
  char p[256];
  path_of(p, sizeof p, name);
  buf[0] = '\0';
  FILE *f = fopen(p, "r");
  if (!f) return buf;
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  buf[n] = '\0';
  fclose(f);
  return buf;
}

/* Entries of dir whose name holds ".pneudrive-" (temporary files). */
static int temporaries(void) {
  DIR *d = opendir(dir);
  int n = 0;
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (strstr(e->d_name, ".pneudrive-")) ++n;
  if (d) closedir(d);
  return n;
}

static pneu_status write_text(FILE *f, void *ctx, pneu_error *err) {
  (void)err;
  fputs(ctx, f);
  return PNEU_OK;
}

static pneu_status write_fail(FILE *f, void *ctx, pneu_error *err) {
  (void)f;
  (void)ctx;
  return pneu_error_set(err, PNEU_EIO, "this writer fails");
}

static pneu_status write_into(const char *name, pneu_file_writer w, const char *text,
                              pneu_error *err) {
  char p[256];
  path_of(p, sizeof p, name);
  return pneu_file_write_atomic(p, w, (void *)text, err);
}

/* Inside a transaction nothing is replaced until the commit; then all are. */
static void test_commit_replaces_all_at_once(void **state) {
  (void)state;
  pneu_error err;
  put("a.txt", "old a");
  put("b.txt", "old b");
  pneu_output_begin();
  assert_int_equal(write_into("a.txt", write_text, "new a", &err), PNEU_OK);
  assert_int_equal(write_into("b.txt", write_text, "new b", &err), PNEU_OK);
  assert_string_equal(text_of("a.txt"), "old a"); /* staged, not yet renamed */
  assert_string_equal(text_of("b.txt"), "old b");
  assert_int_equal(temporaries(), 2);
  assert_int_equal(pneu_output_commit(&err), PNEU_OK);
  assert_string_equal(text_of("a.txt"), "new a");
  assert_string_equal(text_of("b.txt"), "new b");
  assert_int_equal(temporaries(), 0);
}

/* A failed writer: the transaction is aborted, no output changes, no temporary stays. */
static void test_abort_keeps_every_old_file(void **state) {
  (void)state;
  pneu_error err;
  put("a.txt", "old a");
  put("b.txt", "old b");
  pneu_output_begin();
  assert_int_equal(write_into("a.txt", write_text, "new a", &err), PNEU_OK);
  assert_int_equal(write_into("b.txt", write_fail, "", &err), PNEU_EIO);
  assert_int_equal(temporaries(), 1); /* a's, staged */
  pneu_output_abort();
  assert_string_equal(text_of("a.txt"), "old a");
  assert_string_equal(text_of("b.txt"), "old b");
  assert_int_equal(temporaries(), 0);
}

/* A rename that fails midway (the second target became a directory): the first output is
 * replaced, the second is not, the message names both in one line, no temporary stays. */
static void test_commit_failing_midway_says_so(void **state) {
  (void)state;
  pneu_error err;
  put("a.txt", "old a");
  pneu_output_begin();
  assert_int_equal(write_into("a.txt", write_text, "new a", &err), PNEU_OK);
  assert_int_equal(write_into("c.txt", write_text, "new c", &err), PNEU_OK);
  char c[256], sub[256];
  path_of(c, sizeof c, "c.txt");
  assert_int_equal(mkdir(c, 0755), 0);
  path_of(sub, sizeof sub, "c.txt/x"); /* a non-empty directory: rename cannot replace it */
  put("c.txt/x", "x");
  assert_int_equal(pneu_output_commit(&err), PNEU_EIO);
  assert_string_equal(text_of("a.txt"), "new a");
  assert_non_null(strstr(err.message, "already replaced: "));
  assert_non_null(strstr(err.message, "a.txt; left as it was: "));
  assert_non_null(strstr(err.message, "c.txt"));
  assert_null(strchr(err.message, '\n'));
  assert_int_equal(temporaries(), 0);
  unlink(sub);
  rmdir(c);
}

/* The signal handler's function removes every pending temporary file and counts them. */
static void test_remove_temporaries(void **state) {
  (void)state;
  pneu_error err;
  pneu_output_begin();
  assert_int_equal(write_into("a.txt", write_text, "new a", &err), PNEU_OK);
  assert_int_equal(write_into("b.txt", write_text, "new b", &err), PNEU_OK);
  assert_int_equal(temporaries(), 2);
  assert_int_equal(pneu_output_remove_temporaries(), 2);
  assert_int_equal(temporaries(), 0);
  pneu_output_abort();
  assert_int_equal(pneu_output_remove_temporaries(), 0);
}

/* Identity, not spelling: ./x, dir/../x, the absolute path, a symbolic link and a hard link
 * are one file; a file that does not exist yet is one with its other spellings too. */
static void test_file_identity(void **state) {
  (void)state;
  char a[256], abs_a[4096], dot[256], lnk[256], hard[256], other[256], sub[256], up[256];
  put("x.json", "{}");
  put("y.json", "{}");
  path_of(a, sizeof a, "x.json");
  path_of(other, sizeof other, "y.json");
  path_of(lnk, sizeof lnk, "l.json");
  path_of(hard, sizeof hard, "h.json");
  path_of(sub, sizeof sub, "sub");
  assert_int_equal(mkdir(sub, 0755), 0);
  snprintf(dot, sizeof dot, "%s/./x.json", dir);
  snprintf(up, sizeof up, "%s/sub/../x.json", dir);
  assert_int_equal(symlink("x.json", lnk), 0);
  assert_int_equal(link(a, hard), 0);
  char cwd[512];
  assert_non_null(getcwd(cwd, sizeof cwd));
  assert_int_equal(chdir(dir), 0);
  assert_non_null(realpath("x.json", abs_a));
  assert_true(pneu_file_same("x.json", "./x.json"));
  assert_true(pneu_file_same("x.json", abs_a));
  assert_true(pneu_file_same("x.json", up));
  assert_true(pneu_file_same("x.json", dot));
  assert_true(pneu_file_same("l.json", "x.json"));
  assert_true(pneu_file_same("h.json", "x.json"));
  assert_false(pneu_file_same("x.json", other));
  /* not existing yet */
  assert_true(pneu_file_same("new.csv", "./new.csv"));
  assert_true(pneu_file_same("new.csv", "sub/../new.csv"));
  assert_false(pneu_file_same("new.csv", "sub/new.csv"));
  assert_false(pneu_file_same("new.csv", "x.json"));
  assert_int_equal(symlink("new.csv", "dangling.csv"), 0);
  assert_true(pneu_file_same("dangling.csv", "new.csv"));
  assert_int_equal(chdir(cwd), 0);
}

/* A write through a symbolic link replaces the file the link names and keeps the link. */
static void test_write_through_symlink(void **state) {
  (void)state;
  pneu_error err;
  char link[256];
  put("target.txt", "old");
  path_of(link, sizeof link, "link.txt");
  assert_int_equal(symlink("target.txt", link), 0);
  assert_int_equal(write_into("link.txt", write_text, "new", &err), PNEU_OK);
  struct stat sb;
  assert_int_equal(lstat(link, &sb), 0);
  assert_true(S_ISLNK(sb.st_mode));
  assert_string_equal(text_of("target.txt"), "new");
  assert_int_equal(temporaries(), 0);
}

/* The stale temporary file of a dead process is removed by the next write in its directory;
 * one of a live process and a file of another name pattern are kept. */
static void test_stale_temporaries(void **state) {
  (void)state;
  pneu_error err;
  pid_t child = fork();
  if (child == 0) _exit(0);
  assert_true(child > 0);
  assert_int_equal(waitpid(child, NULL, 0), child); /* its pid is now free */
  char stale[64], live[64];
  snprintf(stale, sizeof stale, ".o.csv.pneudrive-%ld.AbC123", (long)child);
  snprintf(live, sizeof live, ".o.csv.pneudrive-%ld.AbC123", (long)getppid());
  put(stale, "partial");
  put(live, "partial");
  put(".o.csv.XYZ123", "not ours");
  assert_int_equal(write_into("o.csv", write_text, "new", &err), PNEU_OK);
  char p[256];
  path_of(p, sizeof p, stale);
  assert_int_equal(access(p, F_OK), -1);
  path_of(p, sizeof p, live);
  assert_int_equal(access(p, F_OK), 0);
  unlink(p);
  path_of(p, sizeof p, ".o.csv.XYZ123");
  assert_int_equal(access(p, F_OK), 0);
  unlink(p);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_commit_replaces_all_at_once),
      cmocka_unit_test(test_abort_keeps_every_old_file),
      cmocka_unit_test(test_commit_failing_midway_says_so),
      cmocka_unit_test(test_remove_temporaries),
      cmocka_unit_test(test_file_identity),
      cmocka_unit_test(test_write_through_symlink),
      cmocka_unit_test(test_stale_temporaries),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
