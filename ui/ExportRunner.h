// The inspector's export: the headless exporter (runExport, identical output) on a worker
// thread with a progress dialog and Cancel, per-object lines for the log, and at the end a
// summary (objects, candidates, images, grasps, failures) with an "Open folder" button.
#pragma once

#include "core/options/Config.h"
#include "core/pipeline/BatchExporter.h"

#include <QFutureWatcher>
#include <QMessageBox>
#include <QObject>
#include <QPointer>
#include <QProgressDialog>
#include <QString>
#include <QThreadPool>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>
class QWidget;

namespace gf::ui {

class ExportRunner : public QObject {
    Q_OBJECT
public:
    /// Dialogs are shown over `window`.
    explicit ExportRunner(QWidget* window);
    /// Cancels a running export and waits for it (records already written stay valid).
    ~ExportRunner() override;

    /// Export `objects` with `cfg` into `dir`; ignored while an export runs. `review`: the live
    /// review's states by object id and candidate id, written into the labels.
    void start(const Config& cfg, const std::vector<ObjectSource>& objects, const QString& dir,
               std::map<std::string, std::map<long long, std::uint8_t>> review = {});
    bool running() const { return running_; }
    void cancel();
    /// The summary of the last finished export.
    const ExportSummary& lastSummary() const { return summary_; }
    /// The summary box of the last export (null before the first or once closed).
    QMessageBox* summaryBox() const { return box_; }

signals:
    void logLine(QString line);
    /// `message` is the one-line summary (also in the log and the status bar).
    void finished(bool ok, QString message);

private:
    struct Outcome {
        ExportSummary summary;
        QString error; ///< the output folder could not be used
    };
    void done();
    void showSummary(const Outcome& o);

    QWidget* window_;
    QThreadPool pool_;
    QFutureWatcher<Outcome> watcher_;
    std::shared_ptr<std::atomic<bool>> cancel_;
    QPointer<QProgressDialog> dialog_;
    QPointer<QMessageBox> box_;
    QString dir_;
    ExportSummary summary_;
    bool running_ = false;
};

} // namespace gf::ui
