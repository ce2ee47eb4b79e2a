// One way to run long work off the GUI thread: runInWorker starts `work` on a new QThread and
// hands its result to `done` on `context`'s thread through a queued call, so the caller's state
// is only ever touched on its own thread. The workbench's perception and loop runs both use it.
#pragma once

#include <QMetaObject>
#include <QObject>
#include <QThread>

#include <memory>
#include <type_traits>
#include <utility>

namespace gw::document {

// `work()` runs on the new thread and must not touch `context`; `done(result)` runs on the
// thread of `context` (the GUI thread) after it. The thread deletes itself when it ends; the
// returned pointer is for running()/wait() until `done` is called.
template <typename Work, typename Done>
QThread* runInWorker(QObject* context, Work work, Done done) {
  using Value = std::decay_t<decltype(work())>;
  QThread* thread = QThread::create([context, work = std::move(work), done = std::move(done)]() mutable {
    auto result = std::make_shared<Value>(work());
    QMetaObject::invokeMethod(
        context, [done, result]() mutable { done(std::move(*result)); }, Qt::QueuedConnection);
  });
  QObject::connect(thread, &QThread::finished, thread, &QObject::deleteLater);
  thread->start();
  return thread;
}

}  // namespace gw::document
