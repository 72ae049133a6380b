/* Replays fuzz corpora without libFuzzer (any compiler, ASan/UBSan presets): every file of the
 * directories given runs once through LLVMFuzzerTestOneInput.
 *   <target>_replay MIN_FILES DIR...   exit 0 when at least MIN_FILES ran, 1 otherwise */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s MIN_FILES DIR...\n", argv[0]);
        return 2;
    }
    static uint8_t buf[1u << 20];
    long files = 0;
    for (int a = 2; a < argc; a++) {
        DIR *d = opendir(argv[a]);
        if (d == NULL) {
            perror(argv[a]);
            return 1;
        }
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            if (e->d_name[0] == '.') {
                continue;
            }
            char path[4096];
            (void)snprintf(path, sizeof path, "%s/%s", argv[a], e->d_name);
            FILE *fp = fopen(path, "rb");
            if (fp == NULL) {
                continue;
            }
            size_t n = fread(buf, 1, sizeof buf, fp);
            (void)fclose(fp);
            /* a private copy of exactly n bytes, so ASan sees any read past the input */
            uint8_t *copy = malloc(n > 0u ? n : 1u);
            if (copy == NULL) {
                return 1;
            }
            memcpy(copy, buf, n);
            (void)LLVMFuzzerTestOneInput(copy, n);
            free(copy);
            files++;
        }
        (void)closedir(d);
    }
    printf("%s: %ld corpus files replayed\n", argv[0], files);
    return files >= atol(argv[1]) ? 0 : 1;
}
