// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Aravis's fake GigE Vision camera (arv-fake-gv-camera-0.8) as a real protocol peer on 127.0.0.1,
// one process per test with a serial of its own: a client that goes away keeps the controller
// privilege of a camera for its heartbeat timeout (about 3 s), so cameras are never shared.

#ifndef GST_CACTI_FAKE_GV_CAMERA_HPP
#define GST_CACTI_FAKE_GV_CAMERA_HPP

#include <arv.h>
#include <gio/gio.h>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cstdio>
#include <string>

class FakeGvCamera
{
public:
    //! Starts the camera with serial @p tag + this process's id; running() says whether it answers.
    explicit FakeGvCamera(const std::string& tag)
    {
        serial_ = tag + std::to_string(getpid());
        GError* err = NULL;
        /* The camera dies with the test: a test that ctest kills at its timeout would otherwise leave
           it holding 127.0.0.1:3956, and every camera test after it would talk to the wrong one. */
        GSubprocessLauncher* launcher = g_subprocess_launcher_new(G_SUBPROCESS_FLAGS_STDOUT_SILENCE);
        g_subprocess_launcher_set_child_setup(
            launcher, [](gpointer) { prctl(PR_SET_PDEATHSIG, SIGKILL); }, NULL, NULL);
        process_ = g_subprocess_launcher_spawn(launcher, &err, "arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s",
                                               serial_.c_str(), NULL);
        g_object_unref(launcher);
        if (!process_) {
            std::fprintf(stderr, "cannot start arv-fake-gv-camera-0.8: %s\n", err->message);
            g_error_free(err);
            return;
        }
        // Discovery only (no control is taken), until the camera answers: at most 20 s.
        for (int i = 0; i < 200 && !running_; ++i) {
            arv_update_device_list();
            for (unsigned d = 0; d < arv_get_n_devices(); ++d)
                if (arv_get_device_id(d) && id() == arv_get_device_id(d))
                    running_ = true;
            if (!running_)
                g_usleep(100000);
        }
        if (!running_)
            std::fprintf(stderr, "arv-fake-gv-camera-0.8 -s %s did not answer\n", serial_.c_str());
    }

    ~FakeGvCamera() { stop(); }

    bool running() const { return running_; }
    //! The Aravis id of the camera, e.g. Aravis-Fake-SRC1234.
    std::string id() const { return "Aravis-Fake-" + serial_; }

    //! Kills the camera, as a camera unplugged mid-stream.
    void stop()
    {
        if (!process_)
            return;
        g_subprocess_force_exit(process_);
        g_subprocess_wait(process_, NULL, NULL);
        g_clear_object(&process_);
        running_ = false;
    }

private:
    std::string serial_;
    GSubprocess* process_ = NULL;
    bool running_ = false;
};

#endif
