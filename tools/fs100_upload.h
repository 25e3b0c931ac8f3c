/*
 * fs100_upload.h - mdq-fs100 --upload-job: write a job file (mdq-plan's CALIB.JBI) to the
 * controller over HSES file control (drivers/fs100/hses_file.h), UDP to HOST:PORT.
 *
 * The controller's file name is the file's base name, which must end in ".JBI" (any case).
 * Without replace an existing file of that name is never touched: the controller refuses
 * the write (0xE28C) and the reason says to give --replace, which deletes it first (a
 * missing file is then fine). Each packet waits timeout_ms for its answer and is sent
 * again MDQ_HSES_FILE_RETRIES times. Returns the exit code: 0 written (one line on stderr
 * says what), 1 refused or failed (one line: the reason and what to do).
 */
#ifndef MDQ_FS100_UPLOAD_H
#define MDQ_FS100_UPLOAD_H

int fs100_upload(const char *host, const char *port, const char *path, int replace,
                 int timeout_ms);

#endif
