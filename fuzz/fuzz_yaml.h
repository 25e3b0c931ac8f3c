/* fuzz_yaml.h - write the input to a private temp file and load it with the real loader. */
#ifndef MDQ_FUZZ_YAML_H
#define MDQ_FUZZ_YAML_H
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static const char *fuzz_yaml_file(const unsigned char *data, size_t size)
{
    static char path[256];
    if (!path[0]) {
        const char *dir = getenv("TMPDIR");
        snprintf(path, sizeof path, "%s/mdq-fuzz-%ld.yaml", dir ? dir : "/tmp", (long)getpid());
    }
    FILE *f = fopen(path, "wb");
    if (!f) abort();
    if (size && fwrite(data, 1, size, f) != size) abort();
    if (fclose(f) != 0) abort();
    return path;
}
#endif
