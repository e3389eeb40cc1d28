#include "ui/ExportRunner.h"

#include "ui/BackgroundWork.h"

#include <QDesktopServices>
#include <QDir>
#include <QMessageBox>
#include <QProgressDialog>
#include <QPushButton>
#include <QUrl>
#include <QtConcurrent/QtConcurrent>

namespace gf::ui {

ExportRunner::ExportRunner(QWidget* window) : QObject(window), window_(window) {
    pool_.setMaxThreadCount(1);
    connect(&watcher_, &QFutureWatcher<Outcome>::finished, this, &ExportRunner::done);
}

ExportRunner::~ExportRunner() {
    cancel();
    watcher_.waitForFinished();
}

void ExportRunner::start(const Config& cfg, const std::vector<ObjectSource>& objects,
                         const QString& dir,
                         std::map<std::string, std::map<long long, std::uint8_t>> review) {
    if (running_)
        return;
    running_ = true;
    dir_ = dir;
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    dialog_ = new QProgressDialog(tr("Exporting %1 objects to %2…").arg(objects.size()).arg(dir),
                                  tr("Cancel"), 0, 1000, window_);
    dialog_->setObjectName("exportProgress");
    dialog_->setAttribute(Qt::WA_DeleteOnClose);
    dialog_->setWindowModality(Qt::WindowModal);
    dialog_->setMinimumDuration(0);
    dialog_->setAutoClose(false);
    dialog_->setAutoReset(false);
    dialog_->setValue(0);
    connect(dialog_, &QProgressDialog::canceled, this, &ExportRunner::cancel);

    ExportOptions opts;
    opts.output = dir.toStdString();
    opts.cancel = cancel_.get();
    auto states = std::make_shared<const std::map<std::string, std::map<long long, std::uint8_t>>>(
        std::move(review));
    opts.review = states->empty() ? nullptr : states.get();
    QPointer<ExportRunner> self = this;
    QPointer<QProgressDialog> dlg = dialog_;
    // Called on the exporter's threads: hand everything to the GUI thread.
    opts.onProgress = [self, dlg](double f) {
        QMetaObject::invokeMethod(
            self.data(),
            [dlg, f] {
                if (dlg)
                    dlg->setValue(int(f * 1000));
            },
            Qt::QueuedConnection);
    };
    opts.onEvent = [self](const ExportEvent& ev) {
        if (ev.kind == ExportEvent::Started || ev.kind == ExportEvent::Progress)
            return;
        const QString line =
            QStringLiteral("export [%1/%2] %3: %4")
                .arg(ev.done)
                .arg(ev.total)
                .arg(QString::fromStdString(ev.name), QString::fromStdString(ev.message));
        QMetaObject::invokeMethod(
            self.data(),
            [self, line] {
                if (self)
                    emit self->logLine(line);
            },
            Qt::QueuedConnection);
    };
    auto cancel = cancel_; // keeps the flag alive while the export runs
    watcher_.setFuture(QtConcurrent::run(&pool_, [cfg, objects, opts, cancel, states]() -> Outcome {
        runAsBackground();
        Outcome o;
        try {
            o.summary = runExport(cfg, objects, opts);
        } catch (const std::exception& e) {
            o.error = QString::fromStdString(e.what());
        }
        return o;
    }));
}

void ExportRunner::cancel() {
    if (cancel_)
        cancel_->store(true);
}

void ExportRunner::done() {
    running_ = false;
    if (dialog_)
        dialog_->close();
    const Outcome o = watcher_.result();
    summary_ = o.summary;
    QString line;
    if (!o.error.isEmpty())
        line = QStringLiteral("error: export failed: %1").arg(o.error);
    else
        line = QStringLiteral("%1: %2 objects, %3 done, %4 failed, %5 candidates, %6 images, %7 "
                              "grasps, %8 s → %9")
                   .arg(o.summary.cancelled ? "export cancelled" : "export finished")
                   .arg(o.summary.objects)
                   .arg(o.summary.done)
                   .arg(o.summary.failed)
                   .arg(o.summary.candidates)
                   .arg(o.summary.images)
                   .arg(o.summary.grasps)
                   .arg(o.summary.wallSeconds, 0, 'f', 1)
                   .arg(QString::fromStdString(o.summary.dataset.string()));
    emit logLine(line);
    for (const auto& [name, err] : o.summary.failures)
        emit logLine(QStringLiteral("export: %1 failed: %2")
                         .arg(QString::fromStdString(name), QString::fromStdString(err)));
    showSummary(o);
    emit finished(o.error.isEmpty(), line);
}

void ExportRunner::showSummary(const Outcome& o) {
    if (box_)
        box_->close();
    const ExportSummary& s = o.summary;
    auto* box = new QMessageBox(window_);
    box->setObjectName("exportSummary");
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->setWindowTitle(tr("Export"));
    if (!o.error.isEmpty()) {
        box->setIcon(QMessageBox::Critical);
        box->setText(tr("The export into %1 failed.").arg(dir_));
        box->setInformativeText(o.error);
    } else {
        box->setIcon(s.failed > 0 || s.cancelled ? QMessageBox::Warning : QMessageBox::Information);
        QString head = s.cancelled ? tr("Export cancelled: %1 of %2 objects written to %3.")
                                   : tr("Exported %1 of %2 objects to %3.");
        head = head.arg(s.done).arg(s.objects).arg(QDir::toNativeSeparators(dir_));
        box->setText(head);
        QString info = tr("%1 grasp candidates, %2 depth images, %3 labelled grasps; %4 failed.")
                           .arg(s.candidates)
                           .arg(s.images)
                           .arg(s.grasps)
                           .arg(s.failed);
        if (s.cancelled)
            info += "\n" + tr("dataset.json lists the finished objects (\"complete\": false).");
        box->setInformativeText(info);
        if (!s.failures.empty()) {
            QString details;
            for (const auto& [name, err] : s.failures)
                details += QString::fromStdString(name + ": " + err) + "\n";
            box->setDetailedText(details);
        }
        QPushButton* open = box->addButton(tr("Open folder"), QMessageBox::ActionRole);
        open->setObjectName("openExportFolder");
        const QString dir = dir_;
        connect(open, &QPushButton::clicked, this,
                [dir] { QDesktopServices::openUrl(QUrl::fromLocalFile(dir)); });
    }
    box->addButton(QMessageBox::Close);
    box_ = box;
    box->open();
}

} // namespace gf::ui
